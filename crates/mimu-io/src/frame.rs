//! One time step of an IMU array, the description of a log and the reader trait every format implements.
use std::fmt;
use std::str::FromStr;

use crate::error::Result;

/// Unit of angular rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum GyroUnit {
    /// Degrees per second (the paper's unit, the mimu default).
    #[serde(rename = "deg/s")]
    DegPerS,
    /// Radians per second (ROS, EuRoC, Kalibr).
    #[serde(rename = "rad/s")]
    RadPerS,
}

impl GyroUnit {
    /// The factor that converts a rate in `self` to a rate in `to`.
    ///
    /// # Examples
    /// ```
    /// use mimu_io::GyroUnit;
    /// let f = GyroUnit::RadPerS.factor_to(GyroUnit::DegPerS);
    /// assert!((f - 57.29577951308232).abs() < 1e-12);
    /// assert_eq!(GyroUnit::DegPerS.factor_to(GyroUnit::DegPerS), 1.0);
    /// ```
    pub fn factor_to(self, to: GyroUnit) -> f64 {
        match (self, to) {
            (GyroUnit::DegPerS, GyroUnit::RadPerS) => core::f64::consts::PI / 180.0,
            (GyroUnit::RadPerS, GyroUnit::DegPerS) => 180.0 / core::f64::consts::PI,
            _ => 1.0,
        }
    }

    /// The unit of an angle integrated from this rate (`deg` or `rad`).
    pub fn angle_unit(self) -> &'static str {
        match self {
            GyroUnit::DegPerS => "deg",
            GyroUnit::RadPerS => "rad",
        }
    }
}

impl fmt::Display for GyroUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            GyroUnit::DegPerS => "deg/s",
            GyroUnit::RadPerS => "rad/s",
        })
    }
}

impl FromStr for GyroUnit {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim() {
            "deg/s" | "dps" | "deg s^-1" => Ok(GyroUnit::DegPerS),
            "rad/s" | "rad s^-1" => Ok(GyroUnit::RadPerS),
            other => Err(format!("unknown gyro unit `{other}` (use deg/s or rad/s)")),
        }
    }
}

/// Unit of specific force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccelUnit {
    /// Metres per second squared.
    MPerS2,
    /// Standard gravities.
    G,
}

/// Standard gravity \[m/s^2\]: the unit `g`.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

impl AccelUnit {
    /// The factor that converts a specific force in `self` to m/s^2.
    ///
    /// # Examples
    /// ```
    /// use mimu_io::AccelUnit;
    /// assert_eq!(AccelUnit::G.to_m_s2(), 9.80665);
    /// assert_eq!(AccelUnit::MPerS2.to_m_s2(), 1.0);
    /// ```
    pub fn to_m_s2(self) -> f64 {
        match self {
            AccelUnit::MPerS2 => 1.0,
            AccelUnit::G => STANDARD_GRAVITY_M_S2,
        }
    }
}

impl fmt::Display for AccelUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            AccelUnit::MPerS2 => "m/s^2",
            AccelUnit::G => "g",
        })
    }
}

/// The log formats mimu reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// mimu array CSV: `t,imu0.gx,imu0.gy,imu0.gz,...`, t in s.
    ArrayCsv,
    /// A single-IMU CSV indexed by sample number (`n_samples,gyr_x,...`, imucal style), deg/s.
    SampleIndexCsv,
    /// A CSV of one IMU under the names people use (`t,gx,gy,gz,ax,ay,az` as ROS-style tools
    /// write it, `rostopic echo -p`, `ros2 bag` exports, ...); several files are one IMU each.
    RosCsv,
    /// EuRoC `imu0/data.csv` (t in ns, rad/s, m/s^2).
    Euroc,
    /// ROS 2 MCAP with `sensor_msgs/msg/Imu` (CDR), one topic per IMU, put on a common grid.
    Mcap,
    /// ROS 2 bag (a directory with `metadata.yaml`, sqlite3 or mcap storage, or one `.db3` file)
    /// with `sensor_msgs/msg/Imu`, one topic per IMU, put on a common grid.
    Ros2Bag,
    /// ROS 1 bag (format 2.0) with `sensor_msgs/Imu`, one topic per IMU, put on a common grid.
    Ros1Bag,
    /// OpenShoe / Osmium MIMU binary packets.
    OpenShoe,
    /// The mimu firmware's own binary log.
    MimuLog,
    /// Arrays in memory ([`crate::memory::MemoryLog`]), not a file format: never detected.
    Memory,
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::ArrayCsv => "mimu array CSV",
            Format::SampleIndexCsv => "sample-index CSV (imucal style)",
            Format::RosCsv => "CSV of one IMU",
            Format::Euroc => "EuRoC imu CSV",
            Format::Mcap => "ROS 2 MCAP (sensor_msgs/msg/Imu)",
            Format::Ros2Bag => "ROS 2 bag (sensor_msgs/msg/Imu)",
            Format::Ros1Bag => "ROS 1 bag (sensor_msgs/Imu)",
            Format::OpenShoe => "OpenShoe / Osmium MIMU packets",
            Format::MimuLog => "mimu firmware binary log",
            Format::Memory => "arrays in memory",
        })
    }
}

/// What a log holds.
#[derive(Debug, Clone, PartialEq)]
pub struct LogMeta {
    /// The format it was read as.
    pub format: Format,
    /// Number of IMUs per frame.
    pub imu_count: usize,
    /// Unit of the gyro values in [`Frame::gyro`].
    pub gyro_unit: GyroUnit,
    /// Unit of the accelerometer values, if there are any.
    pub accel_unit: Option<AccelUnit>,
    /// Nominal sample rate \[Hz\], if the log states it (or it was set on the grid).
    pub nominal_rate_hz: Option<f64>,
    /// A name per IMU (file name, topic, `imu0`, ...).
    pub imu_names: Vec<String>,
    /// How the time of a frame is read (column, unit and why), for `mimu info`.
    pub time_note: Option<String>,
    /// The readings were interpolated onto a common grid from unaligned stamps
    /// ([`crate::grid::GridReader`]): the IMUs' samples of a frame are not taken together.
    pub interpolated: bool,
    /// What the reader assumed or decided that the user should know (an assumed unit, ...).
    pub notes: Vec<String>,
}

impl LogMeta {
    /// Whether the frames carry accelerometer values.
    pub fn has_accel(&self) -> bool {
        self.accel_unit.is_some()
    }
}

/// One time step of the array. Buffers are reused from frame to frame (no allocation per frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Time stamp \[ns\], exactly as the log has it (seconds are derived only for output).
    pub t_ns: i64,
    /// Angular rate per IMU `[x, y, z]` in [`LogMeta::gyro_unit`], sensor frame.
    pub gyro: Vec<[f64; 3]>,
    /// Specific force per IMU in [`LogMeta::accel_unit`]; empty if the log has none.
    pub accel: Vec<[f64; 3]>,
    /// Whether IMU `i` has a real sample at this time (false: beyond the gap bound, not invented).
    pub valid: Vec<bool>,
}

impl Frame {
    /// Time \[s\] (from [`Frame::t_ns`]; near a Unix epoch an `f64` resolves only 0.24 us, so take
    /// differences of `t_ns` where that matters).
    pub fn t_s(&self) -> f64 {
        self.t_ns as f64 * 1e-9
    }

    /// A frame sized for `meta`.
    pub fn for_meta(meta: &LogMeta) -> Self {
        Frame {
            t_ns: 0,
            gyro: vec![[0.0; 3]; meta.imu_count],
            accel: if meta.has_accel() {
                vec![[0.0; 3]; meta.imu_count]
            } else {
                Vec::new()
            },
            valid: vec![true; meta.imu_count],
        }
    }
}

/// Counts a reader gathers while it reads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadStats {
    /// Frames delivered.
    pub frames: u64,
    /// IMU samples interpolated onto the common grid (within the gap bound).
    pub resampled: u64,
    /// IMU samples taken as they are (stamp on the grid, or no grid).
    pub exact: u64,
    /// Input samples not used (outside the common span, or several between two grid points).
    pub dropped: u64,
    /// Grid points where an IMU had no sample within the gap bound (marked invalid).
    pub invalid: u64,
    /// Grid points where no IMU had a sample (left out, not delivered as frames).
    pub empty_grid_points: u64,
    /// Bytes skipped to resynchronise a binary stream.
    pub skipped_bytes: u64,
    /// Records rejected (bad checksum, bad length).
    pub bad_records: u64,
    /// Offset of a damaged or truncated tail of a binary log, if any.
    pub damaged_tail_offset: Option<u64>,
    /// Warnings to show the user.
    pub warnings: Vec<String>,
    /// Warnings beyond [`ReadStats::MAX_WARNINGS`], counted only.
    pub more_warnings: u64,
    /// What each input stream has (messages, intervals, gaps), when the reader joins streams.
    pub streams: Vec<crate::stream_stats::StreamStats>,
    /// Largest spread of the IMUs' stamps within one frame \[ns\], when streams sharing stamps
    /// are joined as they are.
    pub max_stamp_spread_ns: Option<i64>,
}

impl ReadStats {
    /// Most warnings kept (the rest are counted), so memory stays flat on a badly damaged log.
    pub const MAX_WARNINGS: usize = 16;

    /// Adds a warning, keeping at most [`Self::MAX_WARNINGS`].
    pub fn warn(&mut self, message: String) {
        if self.warnings.len() < Self::MAX_WARNINGS {
            self.warnings.push(message);
        } else {
            self.more_warnings += 1;
        }
    }
}

/// A streaming source of frames: memory stays flat whatever the length of the log.
pub trait FrameReader {
    /// What the log holds.
    fn meta(&self) -> &LogMeta;
    /// Fills `frame` with the next time step; `Ok(false)` at the end of the log.
    fn next_frame(&mut self, frame: &mut Frame) -> Result<bool>;
    /// Counts so far (complete after `next_frame` returned `Ok(false)`).
    fn stats(&self) -> ReadStats;
    /// Bytes consumed so far, for progress bars (0 if unknown).
    fn bytes_read(&self) -> u64 {
        0
    }
    /// Total bytes of input, for progress bars (0 if unknown).
    fn bytes_total(&self) -> u64 {
        0
    }
}
