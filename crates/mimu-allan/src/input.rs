//! The samples of a log as the analysis takes them: named channels at one sample rate. Files
//! are read by `mimu-io` (its one table reader for text, its log readers for the rest).

/// One column of samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Column name (without the unit), `"value"` for plain text.
    pub name: String,
    /// Unit from the header, if given.
    pub unit: Option<String>,
    /// The unit the reader assumes for this column's layout when the header states none (used
    /// only when no unit is given otherwise).
    pub assumed_unit: Option<String>,
    /// The samples.
    pub samples: Vec<f64>,
}

impl Channel {
    /// True when the column counts samples (at least three, whole numbers rising by exactly 1,
    /// like a `n_samples` or `index` column): a counter, not a measurement.
    ///
    /// ```
    /// use mimu_allan::input::Channel;
    /// let c = |s: Vec<f64>| Channel { name: "n".into(), unit: None, assumed_unit: None, samples: s };
    /// assert!(c(vec![7.0, 8.0, 9.0, 10.0]).counts_samples());
    /// assert!(!c(vec![7.0, 8.0, 9.5]).counts_samples());
    /// assert!(!c(vec![0.0, 1.0]).counts_samples());
    /// ```
    pub fn counts_samples(&self) -> bool {
        self.samples.len() >= 3
            && self.samples[0].fract() == 0.0
            && self.samples.windows(2).all(|w| w[1] - w[0] == 1.0)
    }
}

/// The channels of a log and its sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Channels in column order.
    pub channels: Vec<Channel>,
    /// Sample rate in Hz (given, or from the `t` column).
    pub rate_hz: f64,
}

/// The items named in `names`, in that order; a name no item has is an error message that
/// lists the names there are (`"no channel 'gz' (there are: gx, gy)"`).
///
/// ```
/// let v = vec![("gx", 1), ("gy", 2), ("gz", 3)];
/// let names = ["gz".to_string(), "gx".to_string()];
/// let p = mimu_allan::input::pick_named(v.clone(), &names, |e| e.0).unwrap();
/// assert_eq!(p, vec![("gz", 3), ("gx", 1)]);
/// let e = mimu_allan::input::pick_named(v, &["ax".to_string()], |e| e.0).unwrap_err();
/// assert_eq!(e, "no channel 'ax' (there are: gx, gy, gz)");
/// ```
pub fn pick_named<T>(
    mut items: Vec<T>,
    names: &[String],
    name_of: impl Fn(&T) -> &str,
) -> Result<Vec<T>, String> {
    let mut picked = Vec::with_capacity(names.len());
    for name in names {
        let Some(k) = items.iter().position(|c| name_of(c) == name) else {
            let have: Vec<&str> = items.iter().map(&name_of).collect();
            return Err(format!(
                "no channel '{name}' (there are: {})",
                have.join(", ")
            ));
        };
        picked.push(items.remove(k));
    }
    Ok(picked)
}

/// Relative disagreement between `--rate` and the `t` column above which the read fails.
pub const RATE_TOLERANCE: f64 = 0.01;

/// True when a given rate departs from the one the time stamps give by more than
/// [`RATE_TOLERANCE`] (relative).
pub fn rate_contradicts(given_hz: f64, from_stamps_hz: f64) -> bool {
    ((given_hz - from_stamps_hz) / from_stamps_hz).abs() > RATE_TOLERANCE
}
