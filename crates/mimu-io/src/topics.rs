//! What the ROS readers (MCAP, ROS 2 bags, ROS 1 bags) share: the list of a file's topics, the
//! choice of the IMU topics to read (all of them, or those asked for), and the checks every
//! message of a topic passes (finite values, strictly increasing stamps).
use std::path::{Path, PathBuf};

use crate::error::{Error, Location, Reason, Result};
use crate::per_imu::ImuSample;

/// The ROS 1 name of the IMU message type.
pub const ROS1_IMU_TYPE: &str = "sensor_msgs/Imu";
/// The ROS 2 name of the IMU message type.
pub const ROS2_IMU_TYPE: &str = "sensor_msgs/msg/Imu";

/// One topic of a log, whatever its type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    /// The topic name, e.g. `/imu0`.
    pub name: String,
    /// The message type, e.g. `sensor_msgs/msg/Imu` (ROS 2) or `sensor_msgs/Imu` (ROS 1).
    pub message_type: String,
    /// Whether mimu can decode its messages as IMU samples (type and encoding).
    pub readable_imu: bool,
}

/// Whether a message type name is the IMU message (ROS 1 or ROS 2 spelling).
///
/// # Examples
/// ```
/// use mimu_io::topics::is_imu_type;
/// assert!(is_imu_type("sensor_msgs/msg/Imu"));
/// assert!(is_imu_type("sensor_msgs/Imu"));
/// assert!(!is_imu_type("std_msgs/msg/String"));
/// ```
pub fn is_imu_type(message_type: &str) -> bool {
    message_type == ROS1_IMU_TYPE || message_type == ROS2_IMU_TYPE
}

/// `/imu0 (sensor_msgs/msg/Imu), /status (std_msgs/msg/String)`, or `none`.
fn listing(topics: &[TopicInfo]) -> String {
    if topics.is_empty() {
        return "none".into();
    }
    topics
        .iter()
        .map(|t| format!("{} ({})", t.name, t.message_type))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The topics to read: every readable IMU topic when `wanted` is empty (in the order of
/// `topics`), else those of `wanted`, in that order. A topic asked for that is not there or not
/// an IMU topic, or a log without an IMU topic, is an error on `path` listing the topics there
/// are with their types.
pub fn select(path: &Path, topics: &[TopicInfo], wanted: &[String]) -> Result<Vec<TopicInfo>> {
    let error = |reason: Reason| Error::content(path, Location::File, reason);
    if wanted.is_empty() {
        let imu: Vec<TopicInfo> = topics.iter().filter(|t| t.readable_imu).cloned().collect();
        if imu.is_empty() {
            return Err(error(Reason::NoImuTopic {
                topics: listing(topics),
            }));
        }
        return Ok(imu);
    }
    let mut out: Vec<TopicInfo> = Vec::new();
    for name in wanted {
        let Some(topic) = topics.iter().find(|t| &t.name == name) else {
            return Err(error(Reason::NoSuchTopic {
                topic: name.clone(),
                topics: listing(topics),
            }));
        };
        if !topic.readable_imu {
            return Err(error(Reason::NotAnImuTopic {
                topic: name.clone(),
                message_type: topic.message_type.clone(),
                topics: listing(topics),
            }));
        }
        if !out.iter().any(|t| &t.name == name) {
            out.push(topic.clone());
        }
    }
    Ok(out)
}

/// The checks of the messages of one topic: finite values and strictly increasing stamps. Counts
/// the messages (1-based in errors).
#[derive(Debug, Clone)]
pub struct TopicCheck {
    path: PathBuf,
    topic: String,
    last_t_ns: Option<i64>,
    count: u64,
}

impl TopicCheck {
    /// The checks of topic `topic` of the log `path`.
    pub fn new(path: &Path, topic: &str) -> Self {
        TopicCheck {
            path: path.to_path_buf(),
            topic: topic.to_string(),
            last_t_ns: None,
            count: 0,
        }
    }

    /// Names `path` in the errors from now on (the next file of a split bag).
    pub fn set_path(&mut self, path: &Path) {
        self.path = path.to_path_buf();
    }

    /// Messages seen so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Counts one more message whose decoding failed for `why`, and makes the error of it.
    pub fn bad_message(&mut self, location: Location, why: &str) -> Error {
        self.count += 1;
        Error::content(
            &self.path,
            location,
            Reason::BadRecord(format!("{} message {}: {why}", self.topic, self.count)),
        )
    }

    /// Counts and checks the next message of the topic.
    pub fn accept(&mut self, location: Location, sample: ImuSample) -> Result<ImuSample> {
        self.count += 1;
        if sample
            .gyro
            .iter()
            .chain(sample.accel.iter())
            .any(|v| !v.is_finite())
        {
            return Err(Error::content(
                &self.path,
                location,
                Reason::Invalid(format!(
                    "{} message {}: a value is not finite",
                    self.topic, self.count
                )),
            ));
        }
        if let Some(previous_ns) = self.last_t_ns
            && sample.t_ns <= previous_ns
        {
            return Err(Error::content(
                &self.path,
                location,
                Reason::TopicTimeNotIncreasing {
                    topic: self.topic.clone(),
                    message: self.count,
                    previous_ns,
                    t_ns: sample.t_ns,
                },
            ));
        }
        self.last_t_ns = Some(sample.t_ns);
        Ok(sample)
    }
}

/// `1700000000.123456789` for 1_700_000_000_123_456_789 ns (exact, no floating point).
///
/// # Examples
/// ```
/// use mimu_io::topics::ns_as_seconds;
/// assert_eq!(ns_as_seconds(1_700_000_000_000_000_005), "1700000000.000000005");
/// assert_eq!(ns_as_seconds(-1_500_000_000), "-1.500000000");
/// ```
pub fn ns_as_seconds(t_ns: i64) -> String {
    let sign = if t_ns < 0 { "-" } else { "" };
    let abs = t_ns.unsigned_abs();
    format!("{sign}{}.{:09}", abs / 1_000_000_000, abs % 1_000_000_000)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn topic(name: &str, message_type: &str) -> TopicInfo {
        TopicInfo {
            name: name.into(),
            message_type: message_type.into(),
            readable_imu: is_imu_type(message_type),
        }
    }

    #[test]
    fn selects_all_imu_topics_or_those_asked_for_and_lists_the_rest_on_error() {
        let path = Path::new("x.bag");
        let topics = [
            topic("/imu0", ROS2_IMU_TYPE),
            topic("/status", "std_msgs/msg/String"),
            topic("/imu1", ROS2_IMU_TYPE),
        ];
        let all = select(path, &topics, &[]).unwrap();
        assert_eq!(all.len(), 2);
        assert_eq!(
            (all[0].name.as_str(), all[1].name.as_str()),
            ("/imu0", "/imu1")
        );
        let one = select(path, &topics, &["/imu1".into(), "/imu1".into()]).unwrap();
        assert_eq!(one.len(), 1);
        assert_eq!(one[0].name, "/imu1");
        let e = select(path, &topics, &["/imu9".into()])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.bag: "), "{e}");
        assert!(e.contains("/imu9"), "{e}");
        assert!(
            e.contains("/imu0 (sensor_msgs/msg/Imu), /status (std_msgs/msg/String), /imu1"),
            "{e}"
        );
        let e = select(path, &topics, &["/status".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("std_msgs/msg/String, not"), "{e}");
        let e = select(path, &topics[1..2], &[]).unwrap_err().to_string();
        assert!(e.contains("no sensor_msgs/Imu topic"), "{e}");
        assert!(e.contains("/status (std_msgs/msg/String)"), "{e}");
    }

    #[test]
    fn stamps_must_increase_and_the_error_names_topic_and_message() {
        let mut check = TopicCheck::new(Path::new("b.db3"), "/imu0");
        let s = |t_ns| ImuSample {
            t_ns,
            gyro: [0.0; 3],
            accel: [0.0; 3],
        };
        check.accept(Location::File, s(10)).unwrap();
        check.accept(Location::File, s(11)).unwrap();
        let e = check.accept(Location::File, s(11)).unwrap_err().to_string();
        assert!(e.contains("b.db3"), "{e}");
        assert!(e.contains("/imu0 message 3"), "{e}");
        assert!(e.contains("0.000000011"), "{e}");
        let mut nan = s(20);
        nan.gyro[1] = f64::NAN;
        let e = check.accept(Location::File, nan).unwrap_err().to_string();
        assert!(e.contains("/imu0 message 4: a value is not finite"), "{e}");
    }
}
