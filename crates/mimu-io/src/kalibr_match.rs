//! Which IMU of a Kalibr chain each IMU of a log is: by topic, by file name, or by an explicit
//! map, never by position.
//!
//! A log names its IMUs by file name (one CSV per IMU), by topic (MCAP) or only by position
//! (`imu0`, `imu1`, ... in an array CSV, a binary log, OpenShoe). A chain's `imu0` is often a
//! camera's IMU that the array does not have, so matching by position would give every IMU its
//! neighbour's rotation without a word. So, without an explicit map:
//! - a topic (a name starting with `/`) matches the chain IMU whose `rostopic` is that topic
//!   (or, if that chain IMU states no topic, whose name is the topic's last segment);
//! - a file name matches the chain IMU whose name (`imu1`) or topic's last segment
//!   (`imu_chatter_B1`) ends its stem after a non-alphanumeric character
//!   (`talbot_ugv_run1_imu1.csv`);
//! - a positional name (`imu{i}` at position `i`) matches nothing.
//!
//! A log IMU matched by none or by several chain IMUs, or two log IMUs matched to one chain
//! IMU, is an error naming them; [`Matching::Map`] (`--kalibr-map imu0=imu1,...`) then says it.
use crate::kalibr::{KalibrChain, KalibrImu};

/// How the log's IMUs are matched to the chain's.
#[derive(Debug, Clone, Copy)]
pub enum Matching<'a> {
    /// By topic or file name (see the module documentation).
    Auto,
    /// The chain name of each log IMU, in log order.
    Names(&'a [String]),
    /// `(log IMU, chain IMU)` pairs; a log IMU is given by its name, its file stem or `imu{i}`
    /// (its position).
    Map(&'a [(String, String)]),
}

/// Why the log's IMUs could not be matched to the chain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatchError {
    /// Log IMUs without exactly one chain IMU.
    #[error(
        "cannot match {} of the log's IMUs to the Kalibr chain ({}): {}; say which is which with --kalibr-map {}",
        .unmatched.len(),
        .chain.join(", "),
        .unmatched.iter().map(|(n, why)| format!("{n}: {why}")).collect::<Vec<_>>().join("; "),
        .example
    )]
    Unmatched {
        /// `(log IMU, why)` of each IMU that could not be matched.
        unmatched: Vec<(String, String)>,
        /// The chain's IMU names (and topics).
        chain: Vec<String>,
        /// An example of the map's syntax for this log.
        example: String,
    },
    /// An explicit list or map that does not fit the log or the chain.
    #[error("{0}")]
    Explicit(String),
}

/// The stem of a file name (the name without its last extension).
fn stem(name: &str) -> &str {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    match base.rsplit_once('.') {
        Some((s, _)) if !s.is_empty() => s,
        _ => base,
    }
}

/// Whether `text` ends with `word` preceded by the start or a non-alphanumeric character.
fn ends_with_word(text: &str, word: &str) -> bool {
    if word.is_empty() || !text.ends_with(word) {
        return false;
    }
    let before = &text[..text.len() - word.len()];
    before
        .chars()
        .next_back()
        .is_none_or(|c| !c.is_ascii_alphanumeric())
}

/// The last segment of a topic, `/a/imu_chatter_B1` -> `imu_chatter_B1`.
fn last_segment(topic: &str) -> &str {
    topic.rsplit('/').next().unwrap_or(topic)
}

/// Whether log IMU `name` at `index` is named only by its position.
fn is_positional(name: &str, index: usize) -> bool {
    name == format!("imu{index}")
}

/// The chain IMU's topic without its leading `/`.
fn topic_of(imu: &KalibrImu) -> Option<&str> {
    imu.rostopic.as_deref().map(|t| t.trim_start_matches('/'))
}

/// The chain IMUs that log IMU `name` names.
fn candidates<'c>(chain: &'c KalibrChain, name: &str) -> Vec<&'c KalibrImu> {
    if name.starts_with('/') {
        let by_topic: Vec<&KalibrImu> = chain
            .imus
            .iter()
            .filter(|imu| topic_of(imu) == Some(name.trim_start_matches('/')))
            .collect();
        if !by_topic.is_empty() {
            return by_topic;
        }
        return chain
            .imus
            .iter()
            .filter(|imu| imu.rostopic.is_none() && imu.name == last_segment(name))
            .collect();
    }
    let s = stem(name);
    chain
        .imus
        .iter()
        .filter(|imu| {
            ends_with_word(s, &imu.name)
                || imu
                    .rostopic
                    .as_deref()
                    .is_some_and(|t| ends_with_word(s, last_segment(t)))
        })
        .collect()
}

impl KalibrChain {
    /// The chain IMU of each log IMU (`log_names` in log order), matched `how`.
    ///
    /// # Examples
    /// ```
    /// use mimu_io::kalibr::KalibrChain;
    /// use mimu_io::kalibr_match::Matching;
    /// let yaml = "imu0:\n  T_i_b:\n  - [1.0, 0.0, 0.0, 0.0]\n  - [0.0, 1.0, 0.0, 0.0]\n  - [0.0, 0.0, 1.0, 0.0]\n  - [0.0, 0.0, 0.0, 1.0]\n  rostopic: /camera/imu\nimu1:\n  T_i_b:\n  - [1.0, 0.0, 0.0, 0.0]\n  - [0.0, 1.0, 0.0, 0.0]\n  - [0.0, 0.0, 1.0, 0.0]\n  - [0.0, 0.0, 0.0, 1.0]\n  rostopic: /imu_chatter_B1\n";
    /// let chain = KalibrChain::parse(yaml, "c.yaml".as_ref()).unwrap();
    /// let by_file = chain.match_imus(&["run1_imu1.csv".into()], Matching::Auto).unwrap();
    /// assert_eq!(by_file[0].name, "imu1");
    /// // an array CSV's `imu0` is a position, not chain IMU imu0 (the camera's)
    /// assert!(chain.match_imus(&["imu0".into()], Matching::Auto).is_err());
    /// let map = [("imu0".to_string(), "imu1".to_string())];
    /// let mapped = chain.match_imus(&["imu0".into()], Matching::Map(&map)).unwrap();
    /// assert_eq!(mapped[0].name, "imu1");
    /// ```
    pub fn match_imus(
        &self,
        log_names: &[String],
        how: Matching,
    ) -> Result<Vec<&KalibrImu>, MatchError> {
        let find = |n: &str| {
            self.imus
                .iter()
                .find(|imu| imu.name == n)
                .ok_or_else(|| MatchError::Explicit(format!("no `{n}` in the Kalibr chain")))
        };
        let matched: Vec<&KalibrImu> = match how {
            Matching::Names(names) => {
                if names.len() != log_names.len() {
                    return Err(MatchError::Explicit(format!(
                        "{} chain names given for {} IMUs in the log",
                        names.len(),
                        log_names.len()
                    )));
                }
                names.iter().map(|n| find(n)).collect::<Result<_, _>>()?
            }
            Matching::Map(pairs) => self.by_map(log_names, pairs)?,
            Matching::Auto => self.by_name(log_names)?,
        };
        for (i, a) in matched.iter().enumerate() {
            if let Some(j) = matched[..i].iter().position(|b| b.name == a.name) {
                return Err(MatchError::Explicit(format!(
                    "log IMUs {} and {} are both given chain IMU {}",
                    log_names[j], log_names[i], a.name
                )));
            }
        }
        Ok(matched)
    }

    fn by_map(
        &self,
        log_names: &[String],
        pairs: &[(String, String)],
    ) -> Result<Vec<&KalibrImu>, MatchError> {
        let mut out: Vec<Option<&KalibrImu>> = vec![None; log_names.len()];
        for (key, chain_name) in pairs {
            let hits: Vec<usize> = (0..log_names.len())
                .filter(|&i| {
                    let n = &log_names[i];
                    n == key || stem(n) == key || *key == format!("imu{i}")
                })
                .collect();
            let i = match hits.as_slice() {
                [i] => *i,
                [] => {
                    return Err(MatchError::Explicit(format!(
                        "--kalibr-map {key}={chain_name}: the log has no IMU `{key}` (it has {})",
                        log_names.join(", ")
                    )));
                }
                _ => {
                    return Err(MatchError::Explicit(format!(
                        "--kalibr-map {key}={chain_name}: `{key}` names several of the log's IMUs"
                    )));
                }
            };
            if out[i].is_some() {
                return Err(MatchError::Explicit(format!(
                    "--kalibr-map: log IMU {} is mapped twice",
                    log_names[i]
                )));
            }
            out[i] = Some(
                self.imus
                    .iter()
                    .find(|imu| imu.name == *chain_name)
                    .ok_or_else(|| {
                        MatchError::Explicit(format!(
                            "--kalibr-map {key}={chain_name}: no `{chain_name}` in the Kalibr chain"
                        ))
                    })?,
            );
        }
        let missing: Vec<&str> = (0..log_names.len())
            .filter(|&i| out[i].is_none())
            .map(|i| log_names[i].as_str())
            .collect();
        if !missing.is_empty() {
            return Err(MatchError::Explicit(format!(
                "--kalibr-map does not say which chain IMU is {}",
                missing.join(", ")
            )));
        }
        Ok(out.into_iter().flatten().collect())
    }

    fn by_name(&self, log_names: &[String]) -> Result<Vec<&KalibrImu>, MatchError> {
        let mut matched = Vec::with_capacity(log_names.len());
        let mut unmatched = Vec::new();
        for (i, name) in log_names.iter().enumerate() {
            if is_positional(name, i) {
                unmatched.push((
                    name.clone(),
                    "the log names it only by its position, which is not a chain IMU".to_string(),
                ));
                continue;
            }
            match candidates(self, name).as_slice() {
                [one] => matched.push(*one),
                [] => unmatched.push((
                    name.clone(),
                    "no chain IMU's name or topic matches it".to_string(),
                )),
                several => unmatched.push((
                    name.clone(),
                    format!(
                        "ambiguous ({})",
                        several
                            .iter()
                            .map(|k| k.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )),
            }
        }
        if unmatched.is_empty() {
            return Ok(matched);
        }
        Err(MatchError::Unmatched {
            unmatched,
            chain: self
                .imus
                .iter()
                .map(|k| match &k.rostopic {
                    Some(t) => format!("{} {t}", k.name),
                    None => k.name.clone(),
                })
                .collect(),
            example: (0..log_names.len())
                .map(|i| format!("imu{i}=CHAIN_IMU"))
                .collect::<Vec<_>>()
                .join(","),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn repo_chain() -> KalibrChain {
        KalibrChain::read(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../tests/data/multi-imu-5-robot/kalibr_imu_chain_000-imu.yaml"),
        )
        .unwrap()
    }

    fn names(m: &[&KalibrImu]) -> Vec<String> {
        m.iter().map(|k| k.name.clone()).collect()
    }

    #[test]
    fn the_robot_files_match_by_name_and_their_topics_by_topic() {
        let chain = repo_chain();
        let files: Vec<String> = (1..=5)
            .map(|i| format!("csl_wlk_run1_imu{i}.csv"))
            .collect();
        let m = chain.match_imus(&files, Matching::Auto).unwrap();
        assert_eq!(names(&m), ["imu1", "imu2", "imu3", "imu4", "imu5"]);
        let topics: Vec<String> = [5, 1, 3].map(|i| format!("/imu_chatter_B{i}")).to_vec();
        let m = chain.match_imus(&topics, Matching::Auto).unwrap();
        assert_eq!(names(&m), ["imu5", "imu1", "imu3"]);
        let by_topic_file = ["imu_chatter_B2.csv".to_string()];
        let m = chain.match_imus(&by_topic_file, Matching::Auto).unwrap();
        assert_eq!(names(&m), ["imu2"]);
    }

    #[test]
    fn positions_and_unknown_or_ambiguous_names_are_errors_naming_them() {
        let chain = repo_chain();
        let array: Vec<String> = (0..5).map(|i| format!("imu{i}")).collect();
        let err = chain
            .match_imus(&array, Matching::Auto)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("imu0: the log names it only by its position"),
            "{err}"
        );
        assert!(err.contains("--kalibr-map imu0=CHAIN_IMU"), "{err}");
        // a topic the chain does not have; a topic named like a chain IMU with another topic
        let err = chain
            .match_imus(&["/imu0".into(), "/other".into()], Matching::Auto)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("/imu0: no chain IMU") && err.contains("/other"),
            "{err}"
        );
        // `myimu1` is not `imu1`
        assert!(
            chain
                .match_imus(&["myimu1.csv".into()], Matching::Auto)
                .is_err()
        );
        // two log IMUs given one chain IMU
        let err = chain
            .match_imus(&["a_imu1.csv".into(), "b_imu1.csv".into()], Matching::Auto)
            .unwrap_err()
            .to_string();
        assert!(err.contains("both given chain IMU imu1"), "{err}");
    }

    #[test]
    fn an_explicit_map_names_log_imus_by_name_stem_or_position() {
        let chain = repo_chain();
        let array: Vec<String> = (0..2).map(|i| format!("imu{i}")).collect();
        let pair = |a: &str, b: &str| (a.to_string(), b.to_string());
        let map = [pair("imu1", "imu3"), pair("imu0", "imu2")];
        let m = chain.match_imus(&array, Matching::Map(&map)).unwrap();
        assert_eq!(names(&m), ["imu2", "imu3"]);
        let files = ["x.csv".to_string(), "y.csv".to_string()];
        let map = [pair("x", "imu5"), pair("y.csv", "imu4")];
        let m = chain.match_imus(&files, Matching::Map(&map)).unwrap();
        assert_eq!(names(&m), ["imu5", "imu4"]);
        for bad in [
            vec![pair("imu0", "imu1")],
            vec![pair("imu0", "imu1"), pair("imu1", "imu9")],
            vec![pair("imu0", "imu1"), pair("imu1", "imu1")],
            vec![pair("imu0", "imu1"), pair("imu7", "imu2")],
        ] {
            assert!(
                chain.match_imus(&array, Matching::Map(&bad)).is_err(),
                "{bad:?}"
            );
        }
    }
}
