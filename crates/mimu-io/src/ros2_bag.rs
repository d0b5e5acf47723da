//! ROS 2 bags as `ros2 bag record` writes them: a directory with `metadata.yaml` and one or more
//! storage files (split bags), `storage_identifier: sqlite3` (`.db3`) or `mcap` (`.mcap`).
//!
//! The bag is given as the directory, as `ros2 bag` takes it, or as the path of its
//! `metadata.yaml`, or as a single `.db3` file. Each `sensor_msgs/msg/Imu` topic (CDR) is one
//! [`SampleStream`] that reads the files in the order `relative_file_paths` lists them.
//!
//! SQLite storage (tables `topics(id, name, type, serialization_format, ...)` and
//! `messages(id, topic_id, timestamp, data)`) is read through `rusqlite` (bundled SQLite, read
//! only), a bounded batch of rows at a time in `(timestamp, id)` order, each batch continuing after
//! the last row of the one before (so memory stays flat whatever the length of the bag). MCAP
//! storage is read by [`crate::mcap_imu`]. Time is `header.stamp` (the message's `timestamp`
//! column or log time when the stamp is zero), in integer ns; rad/s and m/s^2.
use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};

use rusqlite::{Connection, OpenFlags, OptionalExtension};

use crate::error::{Error, Location, Reason, Result};
use crate::mcap_imu::{self, McapTopicStream, decode_imu};
use crate::per_imu::{ImuSample, SampleStream};
use crate::topics::{TopicCheck, TopicInfo, is_imu_type, select};

/// The first bytes of an SQLite 3 database (a ROS 2 `.db3` file).
pub const SQLITE_MAGIC: &[u8] = b"SQLite format 3\0";
/// The file of a ROS 2 bag directory that describes it.
pub const METADATA: &str = "metadata.yaml";
/// Rows fetched from SQLite per query.
const BATCH_ROWS: usize = 256;

/// How a ROS 2 bag stores its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// SQLite 3 (`.db3` files).
    Sqlite3,
    /// MCAP (`.mcap` files).
    Mcap,
}

/// Whether `dir` is a ROS 2 bag directory (it has a `metadata.yaml`).
pub fn is_bag_dir(dir: &Path) -> bool {
    dir.is_dir() && dir.join(METADATA).is_file()
}

/// A ROS 2 bag: its storage and its files, in order.
#[derive(Debug, Clone)]
pub struct Ros2Bag {
    path: PathBuf,
    storage: Storage,
    files: Vec<PathBuf>,
}

/// `value` without YAML quotes.
fn unquote(value: &str) -> &str {
    let v = value.trim();
    for q in ['"', '\''] {
        if let Some(inner) = v.strip_prefix(q).and_then(|r| r.strip_suffix(q)) {
            return inner;
        }
    }
    v
}

/// The scalar of the first `key:` line of `text`, quotes removed.
fn scalar<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    text.lines().find_map(|line| {
        let rest = line.trim_start().strip_prefix(key)?.strip_prefix(':')?;
        let rest = rest.split(" #").next().unwrap_or("");
        Some(unquote(rest))
    })
}

/// The items of the first `key:` sequence of `text`: a block sequence (`- item` lines) or a
/// flow sequence (`[a, b]`).
fn sequence(text: &str, key: &str) -> Option<Vec<String>> {
    let mut lines = text.lines();
    let rest = lines.find_map(|line| line.trim_start().strip_prefix(key)?.strip_prefix(':'))?;
    let rest = rest.trim();
    if let Some(flow) = rest.strip_prefix('[') {
        let inner = flow.split(']').next().unwrap_or("");
        return Some(
            inner
                .split(',')
                .map(unquote)
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect(),
        );
    }
    let mut items = Vec::new();
    for line in lines {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        match t.strip_prefix('-') {
            Some(item) if item.is_empty() || item.starts_with(' ') => {
                items.push(unquote(item).to_string())
            }
            _ => break,
        }
    }
    Some(items)
}

fn sqlite_error(path: &Path, e: rusqlite::Error) -> Error {
    Error::content(path, Location::File, Reason::Database(e.to_string()))
}

fn open_sqlite(path: &Path) -> Result<Connection> {
    Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(|e| sqlite_error(path, e))
}

/// The topics of one `.db3` file, in id order.
fn sqlite_topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let db = open_sqlite(path)?;
    let mut statement = db
        .prepare("SELECT name, type, serialization_format FROM topics ORDER BY id")
        .map_err(|e| sqlite_error(path, e))?;
    let rows = statement
        .query_map([], |row| {
            let name: String = row.get(0)?;
            let message_type: String = row.get(1)?;
            let format: String = row.get(2)?;
            Ok(TopicInfo {
                readable_imu: is_imu_type(&message_type) && format == "cdr",
                name,
                message_type,
            })
        })
        .map_err(|e| sqlite_error(path, e))?;
    rows.collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| sqlite_error(path, e))
}

impl Ros2Bag {
    /// Opens the bag at `path`: its directory, its `metadata.yaml`, or a single storage file
    /// (`.db3`, or `.mcap` by its extension).
    pub fn open(path: &Path) -> Result<Self> {
        let is_metadata = path.file_name().is_some_and(|n| n == METADATA);
        if !path.is_dir() && !is_metadata {
            let storage = if path.extension().is_some_and(|x| x == "mcap") {
                Storage::Mcap
            } else {
                Storage::Sqlite3
            };
            return Ok(Ros2Bag {
                path: path.to_path_buf(),
                storage,
                files: vec![path.to_path_buf()],
            });
        }
        let (dir, metadata) = if is_metadata {
            (
                path.parent().unwrap_or(Path::new(".")).to_path_buf(),
                path.to_path_buf(),
            )
        } else {
            (path.to_path_buf(), path.join(METADATA))
        };
        let text = std::fs::read_to_string(&metadata).map_err(|e| Error::io(&metadata, e))?;
        let meta_error = |reason: Reason| Error::content(&metadata, Location::File, reason);
        if let Some(mode) = scalar(&text, "compression_mode").filter(|m| !m.is_empty()) {
            let format = scalar(&text, "compression_format").unwrap_or("");
            return Err(meta_error(Reason::Invalid(format!(
                "a compressed bag (compression_mode {mode}, compression_format {format}) is not \
                 read; decompress it first (ros2 bag convert)"
            ))));
        }
        let storage = match scalar(&text, "storage_identifier") {
            Some("sqlite3") => Some(Storage::Sqlite3),
            Some("mcap") => Some(Storage::Mcap),
            Some(other) => {
                return Err(meta_error(Reason::Invalid(format!(
                    "storage_identifier `{other}`: only sqlite3 and mcap are read"
                ))));
            }
            None => None,
        };
        let listed = sequence(&text, "relative_file_paths").unwrap_or_default();
        let mut files = Vec::new();
        if listed.is_empty() {
            // no list: every storage file of the directory, in name order
            let entries = std::fs::read_dir(&dir).map_err(|e| Error::io(&dir, e))?;
            for entry in entries {
                let p = entry.map_err(|e| Error::io(&dir, e))?.path();
                if p.extension().is_some_and(|x| x == "db3" || x == "mcap") {
                    files.push(p);
                }
            }
            files.sort();
        } else {
            for name in &listed {
                // older rosbag2 wrote the paths relative to the bag's parent directory
                let candidates = [
                    dir.join(name),
                    dir.parent().map(|p| p.join(name)).unwrap_or_default(),
                    Path::new(name)
                        .file_name()
                        .map(|n| dir.join(n))
                        .unwrap_or_default(),
                ];
                let Some(found) = candidates.into_iter().find(|c| c.is_file()) else {
                    return Err(meta_error(Reason::Invalid(format!(
                        "relative_file_paths lists `{name}`, which is not in {}",
                        dir.display()
                    ))));
                };
                files.push(found);
            }
        }
        if files.is_empty() {
            return Err(meta_error(Reason::Invalid(format!(
                "no storage file (.db3 or .mcap) in {}",
                dir.display()
            ))));
        }
        let storage = match storage {
            Some(s) => s,
            None if files[0].extension().is_some_and(|x| x == "mcap") => Storage::Mcap,
            None => Storage::Sqlite3,
        };
        Ok(Ros2Bag {
            path: path.to_path_buf(),
            storage,
            files,
        })
    }

    /// How the bag stores its messages.
    pub fn storage(&self) -> Storage {
        self.storage
    }

    /// Its storage files, in reading order.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// Every topic of every file of the bag, in name order.
    pub fn topics(&self) -> Result<Vec<TopicInfo>> {
        let mut all: BTreeMap<String, TopicInfo> = BTreeMap::new();
        for file in &self.files {
            let topics = match self.storage {
                Storage::Sqlite3 => sqlite_topics(file)?,
                Storage::Mcap => mcap_imu::topics(file)?
                    .into_iter()
                    .map(|(_, t)| t)
                    .collect(),
            };
            for t in topics {
                all.entry(t.name.clone()).or_insert(t);
            }
        }
        Ok(all.into_values().collect())
    }

    /// One stream per IMU topic: every one when `wanted` is empty, else those of `wanted`.
    pub fn open_topics(&self, wanted: &[String]) -> Result<Vec<Box<dyn SampleStream>>> {
        let topics = self.topics()?;
        Ok(select(&self.path, &topics, wanted)?
            .into_iter()
            .map(|t| {
                Box::new(BagTopicStream {
                    storage: self.storage,
                    files: self.files.clone(),
                    next_file: 0,
                    current: None,
                    check: TopicCheck::new(&self.path, &t.name),
                    topic: t.name,
                }) as Box<dyn SampleStream>
            })
            .collect())
    }
}

/// One stream per IMU topic of the ROS 2 bag at `path` (see [`Ros2Bag::open`]).
pub fn open_topics(path: &Path, wanted: &[String]) -> Result<Vec<Box<dyn SampleStream>>> {
    Ros2Bag::open(path)?.open_topics(wanted)
}

/// The messages of one topic in one `.db3` file, fetched a batch at a time.
struct SqliteTopic {
    path: PathBuf,
    db: Connection,
    topic_id: i64,
    /// `(timestamp, id)` of the last row fetched.
    after: (i64, i64),
    batch: VecDeque<(i64, Vec<u8>)>,
    exhausted: bool,
}

impl SqliteTopic {
    /// `None` when the file has no such topic.
    fn open(path: &Path, topic: &str) -> Result<Option<Self>> {
        let db = open_sqlite(path)?;
        let topic_id: Option<i64> = db
            .query_row("SELECT id FROM topics WHERE name = ?1", [topic], |r| {
                r.get(0)
            })
            .optional()
            .map_err(|e| sqlite_error(path, e))?;
        Ok(topic_id.map(|topic_id| SqliteTopic {
            path: path.to_path_buf(),
            db,
            topic_id,
            after: (i64::MIN, i64::MIN),
            batch: VecDeque::new(),
            exhausted: false,
        }))
    }

    fn fill(&mut self) -> Result<()> {
        let path = &self.path;
        let mut statement = self
            .db
            .prepare_cached(
                "SELECT timestamp, id, data FROM messages WHERE topic_id = ?1 \
                 AND (timestamp, id) > (?2, ?3) ORDER BY timestamp, id LIMIT ?4",
            )
            .map_err(|e| sqlite_error(path, e))?;
        let mut rows = statement
            .query(rusqlite::params![
                self.topic_id,
                self.after.0,
                self.after.1,
                BATCH_ROWS as i64
            ])
            .map_err(|e| sqlite_error(path, e))?;
        let mut n = 0;
        while let Some(row) = rows.next().map_err(|e| sqlite_error(path, e))? {
            let get = |k| -> Result<i64> { row.get(k).map_err(|e| sqlite_error(path, e)) };
            let (timestamp, id) = (get(0)?, get(1)?);
            let data: Vec<u8> = row.get(2).map_err(|e| sqlite_error(path, e))?;
            self.after = (timestamp, id);
            self.batch.push_back((timestamp, data));
            n += 1;
        }
        if n < BATCH_ROWS {
            self.exhausted = true;
        }
        Ok(())
    }

    fn next_decoded(&mut self) -> Result<Option<std::result::Result<ImuSample, String>>> {
        if self.batch.is_empty() && !self.exhausted {
            self.fill()?;
        }
        let Some((timestamp, data)) = self.batch.pop_front() else {
            return Ok(None);
        };
        Ok(Some(decode_imu(&data).map(|(t_ns, gyro, accel)| {
            ImuSample {
                t_ns: if t_ns == 0 { timestamp } else { t_ns },
                gyro,
                accel,
            }
        })))
    }
}

enum FileTopic {
    Sqlite(SqliteTopic),
    Mcap(McapTopicStream),
}

/// The messages of one IMU topic of a ROS 2 bag, file after file.
struct BagTopicStream {
    storage: Storage,
    files: Vec<PathBuf>,
    next_file: usize,
    current: Option<FileTopic>,
    topic: String,
    check: TopicCheck,
}

impl BagTopicStream {
    /// Opens the next file that has the topic; `false` when there is none.
    fn open_next_file(&mut self) -> Result<bool> {
        while let Some(file) = self.files.get(self.next_file) {
            self.next_file += 1;
            let opened = match self.storage {
                Storage::Sqlite3 => SqliteTopic::open(file, &self.topic)?.map(FileTopic::Sqlite),
                Storage::Mcap => mcap_imu::topics(file)?
                    .into_iter()
                    .find(|(_, t)| t.name == self.topic)
                    .map(|(channel, _)| McapTopicStream::open(file, channel, self.topic.clone()))
                    .transpose()?
                    .map(FileTopic::Mcap),
            };
            if let Some(opened) = opened {
                self.check.set_path(file);
                self.current = Some(opened);
                return Ok(true);
            }
        }
        Ok(false)
    }
}

impl SampleStream for BagTopicStream {
    fn name(&self) -> &str {
        &self.topic
    }

    fn has_accel(&self) -> bool {
        true
    }

    fn next_sample(&mut self) -> Result<Option<ImuSample>> {
        loop {
            let decoded = match &mut self.current {
                Some(FileTopic::Sqlite(s)) => s.next_decoded()?,
                Some(FileTopic::Mcap(m)) => m.next_decoded()?,
                None => None,
            };
            match decoded {
                Some(Ok(sample)) => return self.check.accept(Location::File, sample).map(Some),
                Some(Err(why)) => return Err(self.check.bad_message(Location::File, &why)),
                None => {
                    self.current = None;
                    if !self.open_next_file()? {
                        return Ok(None);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_file_list_and_storage_of_metadata_yaml() {
        let text = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  \
                    relative_file_paths:\n    - a_0.db3\n    - \"a_1.db3\"\n  duration:\n    nanoseconds: 1\n";
        assert_eq!(scalar(text, "storage_identifier"), Some("sqlite3"));
        assert_eq!(
            sequence(text, "relative_file_paths").unwrap(),
            ["a_0.db3", "a_1.db3"]
        );
        let same_indent = "relative_file_paths:\n- x.mcap\n- y.mcap\nstorage_identifier: 'mcap'\n";
        assert_eq!(
            sequence(same_indent, "relative_file_paths").unwrap(),
            ["x.mcap", "y.mcap"]
        );
        assert_eq!(scalar(same_indent, "storage_identifier"), Some("mcap"));
        let flow = "relative_file_paths: [p.db3, 'q.db3']\n";
        assert_eq!(
            sequence(flow, "relative_file_paths").unwrap(),
            ["p.db3", "q.db3"]
        );
        assert_eq!(
            scalar("compression_mode: ''\n", "compression_mode"),
            Some("")
        );
    }
}
