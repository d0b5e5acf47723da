//! What a CSV column holds, from the names people give columns: the time, a sample counter, or
//! one axis of a gyro or accelerometer of one IMU.
//!
//! Channel names are matched case-insensitively after the unit is split off
//! ([`super::units::split_name_unit`]) and a tool's prefix is removed (`field.` of
//! `rostopic echo -p`, the leading `.` of `ros2 bag` CSV exports, `imuN.` / `imuN_` of the mimu
//! array CSV, which also gives the IMU index):
//!
//! | quantity | bases (then `x`, `_x`, `.x`, `-x`, ` x`) |
//! |---|---|
//! | gyro | `g`, `w`, `gyr`, `gyro`, `gyroscope`, `omega`, `w_rs_s`, `angular_velocity`, `angularvelocity`, `ang_vel`, `rate` |
//! | accelerometer | `a`, `acc`, `accel`, `accelerometer`, `a_rs_s`, `linear_acceleration`, `linearacceleration`, `lin_acc`, `f` |
//!
//! Time: `t`, `time`, `timestamp`, `stamp`, `header.stamp`, `%time` (`rostopic echo -p`), and
//! the pair `header.stamp.sec` + `header.stamp.nanosec` (or `.nsec`, ROS 1). Sample counters:
//! `n_samples`, `sample`, `samples`, `index`, `idx`, `n`, `sample_index`.

/// The physical quantity of a channel column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Angular rate.
    Gyro,
    /// Specific force.
    Accel,
}

/// What a time-like column is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeKind {
    /// A whole time stamp (`t`, `timestamp`, `field.header.stamp`, ...). `rank`: lower wins when
    /// several are present (a sensor stamp before a recording time).
    Stamp {
        /// Preference among several time columns (0 best).
        rank: u8,
    },
    /// The seconds part of a split stamp (`header.stamp.sec`).
    Sec,
    /// The nanoseconds part of a split stamp (`header.stamp.nanosec` / `.nsec`).
    Nanosec,
}

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Time.
    Time(TimeKind),
    /// A sample counter (`n_samples`, 0, 1, 2, ...).
    SampleIndex,
    /// One axis (0 = x) of one quantity of IMU `imu` (`None`: no `imuN` prefix).
    Channel {
        /// IMU index from an `imuN.` prefix.
        imu: Option<usize>,
        /// Gyro or accelerometer.
        quantity: Quantity,
        /// 0, 1, 2 for x, y, z.
        axis: usize,
    },
    /// Anything else (passed over by the IMU readers, kept by `mimu allan` and `mimu filter`).
    Other,
}

const GYRO_BASES: &[&str] = &[
    "g",
    "w",
    "gyr",
    "gyro",
    "gyroscope",
    "omega",
    "w_rs_s",
    "angular_velocity",
    "angularvelocity",
    "ang_vel",
    "rate",
];
const ACCEL_BASES: &[&str] = &[
    "a",
    "acc",
    "accel",
    "accelerometer",
    "a_rs_s",
    "linear_acceleration",
    "linearacceleration",
    "lin_acc",
    "f",
];

/// The role of a column from its name (without the unit).
///
/// # Examples
/// ```
/// use mimu_io::table::names::{role_of, Role, Quantity, TimeKind};
/// let gyro_x = Role::Channel { imu: None, quantity: Quantity::Gyro, axis: 0 };
/// for name in ["gx", "gyro_x", "wx", "w_RS_S_x", "angular_velocity_x",
///              "field.angular_velocity.x", ".angular_velocity.x", "Gyr_X"] {
///     assert_eq!(role_of(name), gyro_x, "{name}");
/// }
/// assert_eq!(role_of("imu3.az"), Role::Channel { imu: Some(3), quantity: Quantity::Accel, axis: 2 });
/// assert_eq!(role_of("#timestamp"), Role::Time(TimeKind::Stamp { rank: 1 }));
/// assert_eq!(role_of(".header.stamp.nanosec"), Role::Time(TimeKind::Nanosec));
/// assert_eq!(role_of("temperature"), Role::Other);
/// ```
pub fn role_of(name: &str) -> Role {
    let lower = name
        .trim()
        .trim_start_matches(['#', '%'])
        .trim()
        .to_ascii_lowercase();
    let percent_time = name.trim().starts_with('%');
    let mut n = lower.as_str();
    if percent_time && n == "time" {
        // rostopic echo -p: the recording time, a stamp of last resort
        return Role::Time(TimeKind::Stamp { rank: 3 });
    }
    let mut imu = None;
    if let Some(rest) = n.strip_prefix("imu") {
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        if digits > 0 && rest[digits..].starts_with(['.', '_']) {
            imu = rest[..digits].parse().ok();
            n = &rest[digits + 1..];
        }
    }
    for prefix in ["field.", "."] {
        if let Some(rest) = n.strip_prefix(prefix) {
            n = rest;
        }
    }
    match n {
        "header.stamp.sec" | "header.stamp.secs" | "stamp.sec" | "stamp.secs" => {
            return Role::Time(TimeKind::Sec);
        }
        "header.stamp.nanosec"
        | "header.stamp.nsec"
        | "header.stamp.nsecs"
        | "stamp.nanosec"
        | "stamp.nsec"
        | "stamp.nsecs" => return Role::Time(TimeKind::Nanosec),
        "header.stamp" | "stamp" => return Role::Time(TimeKind::Stamp { rank: 0 }),
        "t" | "time" | "timestamp" | "time_stamp" | "ts" => {
            return Role::Time(TimeKind::Stamp { rank: 1 });
        }
        "n_samples" | "sample" | "samples" | "index" | "idx" | "n" | "sample_index" => {
            return Role::SampleIndex;
        }
        _ => {}
    }
    let Some((base, axis)) = split_axis(n) else {
        return Role::Other;
    };
    let quantity = if GYRO_BASES.contains(&base) {
        Quantity::Gyro
    } else if ACCEL_BASES.contains(&base) {
        Quantity::Accel
    } else {
        return Role::Other;
    };
    Role::Channel {
        imu,
        quantity,
        axis,
    }
}

/// `gyro_x` -> (`gyro`, 0): the base and axis of a channel name.
fn split_axis(n: &str) -> Option<(&str, usize)> {
    let axis = match n.as_bytes().last()? {
        b'x' => 0,
        b'y' => 1,
        b'z' => 2,
        _ => return None,
    };
    let base = &n[..n.len() - 1];
    let base = base
        .strip_suffix(['_', '.', '-', ' '])
        .unwrap_or(base)
        .trim_end();
    (!base.is_empty()).then_some((base, axis))
}
