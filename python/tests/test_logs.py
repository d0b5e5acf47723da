"""mimu.read_log on the repository's real logs: every format, values exactly as the files have
them, stamps as integer nanoseconds; refused files and bad options raise with the reader's
message."""
import csv
from decimal import Decimal
import glob
import os

import numpy as np
import pytest

import mimu
from conftest import DATA, data_path

ROBOT = ["csl_wlk_run1_imu1", "csl_wlk_run1_imu2", "csl_wlk_run1_imu3", "csl_wlk_run1_imu4",
         "csl_wlk_run1_imu5", "csl_wlk_run1_imuv", "talbot_ugv_run1_imu1", "talbot_ugv_run1_imu2",
         "talbot_ugv_run1_imu3", "talbot_ugv_run1_imu4", "talbot_ugv_run1_imu5",
         "talbot_ugv_run1_imuv"]


def test_every_robot_log_is_listed():
    # a new file in the set must be added here, a missing one fails in data_path
    have = sorted(os.path.basename(p)[:-4] for p in glob.glob(os.path.join(DATA, "multi-imu-5-robot", "*_imu*.csv")))
    assert have == sorted(ROBOT)


@pytest.mark.parametrize("name", ROBOT)
def test_robot_csv_exact(name):
    path = data_path("multi-imu-5-robot", name + ".csv")
    log = mimu.read_log(path)
    with open(path) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    # the real IMUs: t in ns, gx..gz, ax..az; the virtual IMU: t in s, ax..az, wx..wz
    gyro = [head.index(c) for c in (("gx", "gy", "gz") if "gx" in head else ("wx", "wy", "wz"))]
    acc = [head.index(c) for c in ("ax", "ay", "az")]
    t = np.array([int(Decimal(r[0]) * (10**9 if "." in r[0] else 1)) for r in rows[1:]], dtype=np.int64)
    v = np.array([[float(r[k]) for k in gyro + acc] for r in rows[1:]])
    assert log.t_ns.dtype == np.int64 and log.gyro.dtype == np.float64
    np.testing.assert_array_equal(log.t_ns, t)
    assert log.gyro.shape == (len(t), 1, 3) and log.accel.shape == (len(t), 1, 3)
    np.testing.assert_array_equal(log.gyro[:, 0, :], v[:, :3])
    np.testing.assert_array_equal(log.accel[:, 0, :], v[:, 3:])
    assert log.valid.shape == (len(t), 1) and log.valid.all()
    assert log.imu_names == [name + ".csv"]
    assert (log.gyro_unit, log.accel_unit) == ("rad/s", "m/s^2")
    assert any("rad/s assumed" in n for n in log.notes)
    assert log.rate_hz == pytest.approx((len(t) - 1) * 1e9 / (t[-1] - t[0]), rel=1e-12)
    assert len(log) == len(t)


def test_robot_gyro_unit_override():
    path = data_path("multi-imu-5-robot", "csl_wlk_run1_imu1.csv")
    assert mimu.read_log(path, gyro_unit="deg/s").gyro_unit == "deg/s"


def test_several_per_imu_csvs_on_one_grid():
    paths = [data_path("multi-imu-5-robot", f"csl_wlk_run1_imu{i}.csv") for i in (1, 2, 3)]
    log = mimu.read_log(paths, rate_hz=100.0)
    assert log.gyro.shape[1:] == (3, 3) and log.valid.shape[1] == 3
    assert log.imu_names == [os.path.basename(p) for p in paths]
    # grid points 10 ms apart; points where no IMU has a sample are left out
    d = np.diff(log.t_ns)
    assert np.all(d % 10_000_000 == 0) and np.median(d) == 10_000_000


def expected_bag_rows(topic):
    with open(data_path("bags", "expected.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["topic"] == topic]
    t = np.array([int(r["stamp_ns"]) for r in rows], dtype=np.int64)
    g = np.array([[float(r[k]) for k in ("gx", "gy", "gz")] for r in rows])
    a = np.array([[float(r[k]) for k in ("ax", "ay", "az")] for r in rows])
    order = np.argsort(t, kind="stable")
    return t[order], g[order], a[order]


BAGS = ["ros1.bag", "ros1_bz2.bag", "ros1_lz4.bag", "ros2_mcap", "ros2_sqlite3",
        os.path.join("ros2_mcap", "ros2_mcap.mcap"), os.path.join("ros2_sqlite3", "ros2_sqlite3.db3")]


@pytest.mark.parametrize("bag", BAGS)
@pytest.mark.parametrize("topic", ["/imu0", "/imu1"])
def test_bag_one_topic_exact(bag, topic):
    log = mimu.read_log(data_path("bags", bag), topics=[topic])
    t, g, a = expected_bag_rows(topic)
    assert log.imu_names == [topic]
    np.testing.assert_array_equal(log.t_ns, t)
    np.testing.assert_array_equal(log.gyro[:, 0, :], g)
    np.testing.assert_array_equal(log.accel[:, 0, :], a)
    assert log.resampled == 0


@pytest.mark.parametrize("bag", BAGS)
def test_bag_both_topics_on_a_grid(bag):
    log = mimu.read_log(data_path("bags", bag))
    assert log.imu_names == ["/imu0", "/imu1"]
    assert log.gyro.shape == (log.frames, 2, 3) and log.accel.shape == (log.frames, 2, 3)
    assert log.frames > 250 and log.rate_hz == pytest.approx(200.0, rel=1e-3)
    assert log.format.startswith("ROS 2" if "ros2" in bag else "ROS 1")


def test_bag_unknown_topic_names_the_topics():
    with pytest.raises(ValueError, match=r"no topic `/nope`; the topics are: .*/imu0"):
        mimu.read_log(data_path("bags", "ros1.bag"), topics=["/nope"])


# every readable file of tests/data/csv holds the same three samples (see its PROVENANCE.md)
GOOD_CSV = ["array_with_comments.csv", "bom_crlf.csv", "euroc_data.csv", "quoted.csv",
            "ros2_export.csv", "rostopic_echo_p.csv", "seconds_from_zero.csv",
            "semicolon_decimal_comma.csv", "tab.tsv", "unit_suffix.csv", "units_row.csv",
            "whitespace.txt"]
GYRO = np.array([[1.5, -2.25, 0.125], [1.75, -2.0, 0.25], [2.0, -1.75, 0.375]])
ACCEL = np.array([[0.5, -0.25, 9.75], [0.75, -0.5, 9.5], [1.0, -0.75, 9.25]])


@pytest.mark.parametrize("name", GOOD_CSV)
def test_table_reader_rules(name):
    log = mimu.read_log(data_path("csv", name))
    np.testing.assert_array_equal(log.gyro[:, 0, :], GYRO)
    np.testing.assert_array_equal(np.diff(log.t_ns), [10_000_000, 10_000_000])
    np.testing.assert_allclose(log.t_s, [0.0, 0.01, 0.02], rtol=0, atol=1e-15)
    if log.accel is not None:
        # an accelerometer in g (unit_suffix.csv: `ax(g)`) is read in m/s^2
        g = 9.80665 if name == "unit_suffix.csv" else 1.0
        assert log.accel_unit == "m/s^2"
        np.testing.assert_allclose(log.accel[:, 0, :], ACCEL * g, rtol=1e-15, atol=0)


def test_array_csv_second_imu():
    log = mimu.read_log(data_path("csv", "array_with_comments.csv"))
    assert log.imu_names == ["imu0", "imu1"] and log.gyro_unit == "deg/s"
    np.testing.assert_array_equal(log.gyro[:, 1, :], -GYRO)


@pytest.mark.parametrize("name, message", [
    ("accel_in_deg_per_s.csv", "is a specific force but its unit `deg/s`"),
    ("ambiguous_integer_time.csv", "could be s, ms or ns"),
    ("ns_then_fraction.csv", "has a fraction"),
])
def test_refused_csv(name, message):
    with pytest.raises(ValueError, match=message) as e:
        mimu.read_log(data_path("csv", name))
    assert name in str(e.value)


def test_time_unit_resolves_ambiguous_time():
    log = mimu.read_log(data_path("csv", "ambiguous_integer_time.csv"), time_unit="ms")
    np.testing.assert_array_equal(np.diff(log.t_ns), [1_000_000, 1_000_000])


def test_sample_index_csv_needs_the_rate():
    path = data_path("single-imu-calibration-session", "example_ferraris_session.csv")
    with pytest.raises(ValueError, match="needs the sample rate"):
        mimu.read_log(path)
    log = mimu.read_log(path, rate_hz=100.0)
    assert log.frames > 1000 and log.rate_hz == pytest.approx(100.0)


def test_path_like_and_mimu_simulated_log(tmp_path):
    import pathlib
    sim = mimu.simulate(2.0, seed=1)
    p = tmp_path / "sim.csv"
    sim.to_csv(p)
    log = mimu.read_log(pathlib.Path(p))
    assert log.imu_names == ["imu0", "imu1", "imu2", "imu3"] and log.rate_hz == pytest.approx(200.0)
    np.testing.assert_allclose(log.gyro, sim.gyro, rtol=0, atol=5e-7)


def test_missing_file_is_file_not_found(tmp_path):
    missing = tmp_path / "nope.csv"
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        mimu.read_log(missing)


def test_directory_that_is_not_a_bag(tmp_path):
    with pytest.raises(ValueError, match="not a ROS 2 bag"):
        mimu.read_log(tmp_path)


@pytest.mark.parametrize("kw, message", [
    (dict(gyro_unit="furlong/s"), "unknown gyro unit"),
    (dict(time_unit="fortnight"), "time_unit"),
    (dict(rate_hz=-1.0), "rate_hz -1"),
])
def test_bad_options(kw, message):
    with pytest.raises(ValueError, match=message):
        mimu.read_log(data_path("csv", "bom_crlf.csv"), **kw)


def test_bad_path_type():
    with pytest.raises(TypeError):
        mimu.read_log(42)
