#!/usr/bin/env python3
"""Writes the small ROS bags the mimu-io and mimu CLI tests read, with the `rosbags` package as
the reference writer, and `expected.csv`: every IMU message the bags hold.

Run from this directory (it refuses to overwrite: delete the outputs first):

    python3 -m venv /tmp/rbvenv && /tmp/rbvenv/bin/pip install rosbags
    /tmp/rbvenv/bin/python make_bags.py

Outputs (all with the same messages):
  ros2_sqlite3/   ROS 2 bag directory, sqlite3 storage (metadata.yaml + .db3)
  ros2_mcap/      ROS 2 bag directory, mcap storage (metadata.yaml + .mcap)
  ros1.bag        ROS 1 bag (format 2.0), chunks uncompressed
  ros1_bz2.bag    ROS 1 bag, bz2 chunks
  ros1_lz4.bag    ROS 1 bag, lz4 chunks
  expected.csv    topic,stamp_ns,gx,gy,gz,ax,ay,az (floats as Python repr: exact)

Two sensor_msgs/msg/Imu topics, /imu0 and /imu1, 200 Hz, N messages each, stamped around
1.7e9 s (Unix epoch) with integer-ns jitter; the message (record) time is the stamp plus a
transport delay, except message 10 of /imu1, whose header stamp is zero (its time is then the
record time). Orientation and every covariance are filled with distinct values, so a decoder
that reads the wrong offset fails. A std_msgs/msg/String topic /status is not an IMU.
"""

import random
from pathlib import Path

from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

SEED = 20240611
N = 300
PERIOD_NS = 5_000_000  # 200 Hz
T0_NS = 1_700_000_000_123_456_789
TOPICS = [("/imu0", "imu0", 0), ("/imu1", "imu_link_1", 1_234_567)]
ZERO_STAMP = ("/imu1", 10)
HERE = Path(__file__).resolve().parent


def messages():
    """(record time ns, topic, frame_id, stamp ns in the header, gyro, accel, k) in record order,
    and the expected rows."""
    rng = random.Random(SEED)
    out = []
    for topic, frame, offset_ns in TOPICS:
        for k in range(N):
            stamp = T0_NS + offset_ns + k * PERIOD_NS + rng.randrange(-40_000, 40_000)
            delay = rng.randrange(100_000, 900_000)
            gyro = [rng.gauss(0.0, 0.01) + b for b in (0.001, -0.002, 0.0005)]
            accel = [rng.gauss(0.0, 0.05) + b for b in (0.1, -0.2, 9.80665)]
            out.append((stamp + delay, topic, frame, stamp, gyro, accel, k))
    out.sort(key=lambda m: m[0])
    return out


def status_messages():
    return [(T0_NS + 500_000_000 * k + 777, f"status {k}") for k in range(4)]


def imu_msg(store, frame, stamp_ns, gyro, accel, k):
    Imu = store.types["sensor_msgs/msg/Imu"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    Quaternion = store.types["geometry_msgs/msg/Quaternion"]
    Vector3 = store.types["geometry_msgs/msg/Vector3"]
    import numpy as np

    cov = np.array([0.001 * (j + 1) + 1e-6 * k for j in range(9)], dtype=np.float64)
    kw = {}
    if "seq" in Header.__dataclass_fields__:
        kw["seq"] = k
    header = Header(
        stamp=Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000),
        frame_id=frame,
        **kw,
    )
    return Imu(
        header=header,
        orientation=Quaternion(x=0.1, y=-0.2, z=0.3, w=0.927),
        orientation_covariance=cov * 2,
        angular_velocity=Vector3(x=gyro[0], y=gyro[1], z=gyro[2]),
        angular_velocity_covariance=cov * 3,
        linear_acceleration=Vector3(x=accel[0], y=accel[1], z=accel[2]),
        linear_acceleration_covariance=cov * 5,
    )


def header_stamp(topic, k, stamp):
    return 0 if (topic, k) == ZERO_STAMP else stamp


def write_ros2(name, plugin):
    store = get_typestore(Stores.ROS2_HUMBLE)
    String = store.types["std_msgs/msg/String"]
    with Writer2(HERE / name, version=9, storage_plugin=plugin) as w:
        conns = {
            t: w.add_connection(t, "sensor_msgs/msg/Imu", typestore=store) for t, _, _ in TOPICS
        }
        status = w.add_connection("/status", "std_msgs/msg/String", typestore=store)
        events = [(t, "imu", m) for m in messages() for t in [m[0]]]
        events += [(t, "status", s) for t, s in status_messages()]
        events.sort(key=lambda e: e[0])
        for t, kind, m in events:
            if kind == "status":
                w.write(status, t, store.serialize_cdr(String(data=m), "std_msgs/msg/String"))
                continue
            _, topic, frame, stamp, gyro, accel, k = m
            msg = imu_msg(store, frame, header_stamp(topic, k, stamp), gyro, accel, k)
            w.write(conns[topic], t, store.serialize_cdr(msg, "sensor_msgs/msg/Imu"))


def write_ros1(name, compression):
    store = get_typestore(Stores.ROS1_NOETIC)
    String = store.types["std_msgs/msg/String"]
    w = Writer1(HERE / name)
    if compression is not None:
        w.set_compression(compression)
    # small chunks, so that a bag has many (and connections are spread over them)
    w.chunk_threshold = 16 * 1024
    with w:
        conns = {
            t: w.add_connection(t, "sensor_msgs/msg/Imu", typestore=store) for t, _, _ in TOPICS
        }
        status = w.add_connection("/status", "std_msgs/msg/String", typestore=store)
        events = [(m[0], "imu", m) for m in messages()]
        events += [(t, "status", s) for t, s in status_messages()]
        events.sort(key=lambda e: e[0])
        for t, kind, m in events:
            if kind == "status":
                w.write(status, t, store.serialize_ros1(String(data=m), "std_msgs/msg/String"))
                continue
            _, topic, frame, stamp, gyro, accel, k = m
            msg = imu_msg(store, frame, header_stamp(topic, k, stamp), gyro, accel, k)
            w.write(conns[topic], t, store.serialize_ros1(msg, "sensor_msgs/msg/Imu"))


def write_expected():
    rows = []
    for t, topic, _, stamp, gyro, accel, k in messages():
        expected_ns = t if (topic, k) == ZERO_STAMP else stamp
        rows.append((topic, k, expected_ns, gyro, accel))
    rows.sort(key=lambda r: (r[0], r[1]))
    with open(HERE / "expected.csv", "x") as f:
        f.write("topic,stamp_ns,gx,gy,gz,ax,ay,az\n")
        for topic, _, ns, gyro, accel in rows:
            f.write(",".join([topic, str(ns)] + [repr(float(v)) for v in gyro + accel]) + "\n")


if __name__ == "__main__":
    write_ros2("ros2_sqlite3", StoragePlugin.SQLITE3)
    write_ros2("ros2_mcap", StoragePlugin.MCAP)
    write_ros1("ros1.bag", None)
    write_ros1("ros1_bz2.bag", Writer1.CompressionFormat.BZ2)
    write_ros1("ros1_lz4.bag", Writer1.CompressionFormat.LZ4)
    write_expected()
