//! mimu-io: the log formats of the mimu pipeline, streamed with flat memory.
//!
//! - [`table`]: the one reader of tabular text (CSV from any tool): dialect, column names and
//!   units people use, time read exactly as integer nanoseconds;
//! - [`csv_array`]: IMU logs in CSV through [`table`] (the mimu array CSV, one IMU's CSV from
//!   ROS tools or EuRoC, imucal's sample-index CSV);
//! - [`per_imu`]: one IMU's CSV as a stream of samples; [`merge`]: streams that share stamps
//!   joined as they are; [`grid`]: streams that do not, put on a common time grid with a gap
//!   bound (beyond it samples are invalid, never invented); [`stream_stats`]: what each stream has;
//! - [`mcap_imu`]: ROS 2 MCAP with `sensor_msgs/msg/Imu` (CDR), one topic per IMU;
//! - [`ros2_bag`]: ROS 2 bag directories (`metadata.yaml` + `.db3` or `.mcap` files, split bags
//!   too), SQLite storage through `rusqlite`, MCAP storage through [`mcap_imu`];
//! - [`ros1_bag`]: ROS 1 bags (format 2.0, chunks none / bz2 / lz4) with `sensor_msgs/Imu`;
//! - [`topics`]: the topic choice of the ROS readers ([`ReadOptions::topics`]) and the checks of
//!   each topic's messages;
//! - [`mimu_log_stream`]: the firmware's binary log (decoded by `mimu-log`);
//! - [`openshoe`]: OpenShoe / Osmium MIMU binary packets (checksum, resync, skipped bytes);
//! - [`calib`]: the calibration TOML; [`kalibr`] (+ [`yaml`]): Kalibr's imu chain (`T_i_b`),
//!   [`kalibr_match`]: which chain IMU each log IMU is;
//! - [`open`]: format detection and [`open_log`]; [`memory`]: arrays already in memory as a
//!   frame reader.
//!
//! Every error names the file, the line or byte offset and the reason ([`Error`]).
//!
//! # Examples
//! ```
//! use mimu_io::{open_log, Frame, ReadOptions};
//! let path = std::env::temp_dir().join(format!("mimu-io-doc-{}.csv", std::process::id()));
//! std::fs::write(&path, "# gyro_unit=deg/s\nt,imu0.gx,imu0.gy,imu0.gz\n0.0,1,2,3\n0.005,4,5,6\n").unwrap();
//! let mut log = open_log(&[path.clone()], &ReadOptions::default()).unwrap();
//! let mut frame = Frame::for_meta(log.meta());
//! assert!(log.next_frame(&mut frame).unwrap());
//! assert_eq!(frame.gyro[0], [1.0, 2.0, 3.0]);
//! assert!(log.next_frame(&mut frame).unwrap());
//! assert!(!log.next_frame(&mut frame).unwrap());
//! std::fs::remove_file(path).unwrap();
//! ```
#![forbid(unsafe_code)]

pub mod calib;
pub mod csv_array;
pub mod csv_write;
pub mod error;
pub mod frame;
pub mod grid;
pub mod kalibr;
pub mod kalibr_match;
pub mod mcap_imu;
pub mod memory;
pub mod merge;
pub mod mimu_log_stream;
pub mod npy;
pub mod open;
pub mod openshoe;
pub mod per_imu;
pub mod ros1_bag;
pub mod ros2_bag;
pub mod stream_stats;
pub mod table;
pub mod text;
pub mod topics;
mod window;
pub mod yaml;

pub use calib::{Calibration, ImuCalibration};
pub use csv_array::ReadOptions;
pub use csv_write::CsvWriter;
pub use error::{Error, Location, Reason, Result};
pub use frame::{AccelUnit, Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};
pub use open::{detect, open_log};
