"""mimu.calibrate and mimu.fuse / fuse_log: the known truth of the simulator recovered, and the
same numbers as `mimu calibrate` and `mimu fuse` on the same files (the CLI built from this
tree: target/release/mimu, which scripts/test.d/40-python.sh builds)."""
import json
import os
import subprocess
import warnings

import numpy as np
import pytest

import mimu
from conftest import ROOT, assert_gil_released, data_path

MIMU = os.path.join(ROOT, "target", "release", "mimu")

# the 'paper' preset's injected bias [deg/s] and ARW [deg/sqrt(s)] per IMU and axis
# (`mimu simulate --preset paper --dump-config`)
PAPER_BIAS = [[0.42, -0.81, 0.27], [-0.35, 0.64, -0.52], [0.18, 0.33, 0.71], [-0.66, -0.24, 0.09]]
PAPER_ARW = [[0.0108, 0.0107, 0.0126], [0.0095, 0.0094, 0.0087], [0.0106, 0.0111, 0.01],
             [0.0103, 0.0103, 0.0108]]


def cli(*args):
    assert os.path.exists(MIMU), f"{MIMU} missing: cargo build --release -p mimu-cli"
    return subprocess.run([MIMU, *map(str, args)], capture_output=True, text=True)


def cli_ok(*args):
    r = cli(*args)
    assert r.returncode == 0, r.stderr
    return r


def read_fused_csv(path):
    """`mimu fuse`'s CSV: (t [s], rows [n, 3]), every number parsed exactly."""
    t, rows = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or line.startswith("t,"):
                continue
            cells = [float(c) for c in line.strip().split(",")]
            t.append(cells[0])
            rows.append(cells[1:])
    return np.array(t), np.array(rows)


def robot_imus(run="talbot_ugv_run1"):
    return [data_path("multi-imu-5-robot", f"{run}_imu{i}.csv") for i in range(1, 6)]


@pytest.fixture(scope="module")
def rest_then_motion(tmp_path_factory):
    """120 s of the paper array: 60 s at rest, then 30 deg/s about z; the mimu array CSV of it."""
    sim = mimu.simulate(120.0, seed=3, profile="seq:static@60,rate:30:z@60")
    path = tmp_path_factory.mktemp("sim") / "array.csv"
    sim.to_csv(path)
    return sim, path


# --- calibrate ------------------------------------------------------------------------------

def test_calibrate_recovers_the_injected_bias_and_arw():
    # 10 min at rest: the mean's error is the noise over 120 000 samples plus the bias walk
    # (RRW ~ 1e-4 deg/s/sqrt(s): ~2e-3 deg/s over 600 s); the ARW at tau = 1 s from ~600
    # independent seconds scatters by ~4 % (and the quantum of 1/16.4 deg/s adds 0.7 %)
    sim = mimu.simulate(600.0, seed=11)
    c = mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz)
    assert c["rate_hz"] == 200.0 and c["gyro_unit"] == "deg/s" and len(c["imu"]) == 4
    assert "Allan" in c["arw_method"]
    for i, imu in enumerate(c["imu"]):
        assert imu["index"] == i and imu["samples"] == 120_000
        np.testing.assert_allclose(imu["bias"], PAPER_BIAS[i], atol=5e-3)
        np.testing.assert_allclose(imu["arw"], PAPER_ARW[i], rtol=0.10)
        assert all(np.isfinite(imu["std"]))


def test_calibrate_takes_one_imu_as_frames_by_3_and_a_static_window():
    sim = mimu.simulate(240.0, seed=2, profile="seq:static@60,rate:90@180")
    one = mimu.calibrate(sim.gyro[:, 1, :], rate_hz=200.0, static_until_s=60.0)
    assert len(one["imu"]) == 1 and one["imu"][0]["samples"] == 12_000
    np.testing.assert_allclose(one["imu"][0]["bias"], PAPER_BIAS[1], atol=0.01)
    # the whole log taken as it is (with the turn) gives a bias of about 90 * 3/4 deg/s on z
    whole = mimu.calibrate(sim.gyro[:, 1, :], rate_hz=200.0, whole_log=True)
    assert whole["imu"][0]["bias"][2] > 60.0
    # by default only the stretch at rest is used: the first 60 s, not the sine after it (a
    # turn at a constant rate passes the moving-variance test, gyroscopes alone cannot tell it
    # from rest)
    moving = mimu.simulate(120.0, seed=2, profile="seq:static@60,sine:0.5:45@60")
    found = mimu.calibrate(moving.gyro[:, 1, :], rate_hz=200.0)
    assert 10_000 <= found["imu"][0]["samples"] <= 12_000, found["imu"][0]["samples"]
    np.testing.assert_allclose(found["imu"][0]["bias"], PAPER_BIAS[1], atol=0.01)
    assert "found at rest by the moving-variance test" in found["source"]


def test_calibrate_finds_the_stretches_at_rest_as_the_cli_does(tmp_path):
    # at rest, a 0.5 Hz sine, at rest again: both commands use the two rests and agree
    sim = mimu.simulate(60.0, seed=2, profile="seq:static@20,sine:0.5:45@20,static@20")
    csv = tmp_path / "mixed.csv"
    sim.to_csv(csv)
    mine = mimu.calibrate(str(csv))
    out = tmp_path / "cli.toml"
    cli_ok("calibrate", csv, "-o", out)
    assert mine == mimu.read_calibration(out)
    assert "2 segment(s)" in mine["source"], mine["source"]
    for i, imu in enumerate(mine["imu"]):
        assert imu["samples"] <= 8_000
        np.testing.assert_allclose(imu["bias"], PAPER_BIAS[i], atol=0.02)
    # the shortest stretch kept: 25 s leaves none of the 20 s rests
    with pytest.raises(ValueError, match="no stretch at rest of at least 25 s"):
        mimu.calibrate(str(csv), min_static_s=25.0)


def test_a_log_in_motion_throughout_is_refused_with_the_cli_message(tmp_path):
    sim = mimu.simulate(60.0, seed=1, profile="sine:0.5:45")
    csv = tmp_path / "sine.csv"
    sim.to_csv(csv)
    with pytest.raises(ValueError) as e:
        mimu.calibrate(str(csv))
    assert "no stretch at rest" in str(e.value)
    r = cli("calibrate", csv, "-o", tmp_path / "c.toml")
    assert r.returncode != 0 and str(e.value) in r.stderr, (str(e.value), r.stderr)
    # arrays too
    with pytest.raises(ValueError, match="no stretch at rest"):
        mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz)
    # given whole or as a window, the data are tested too, and refused as with --whole-log
    with pytest.raises(ValueError, match="the data given as static move: 60 of 60 windows"):
        mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, whole_log=True)
    with pytest.raises(ValueError, match="the data given as static move: 30 of 30 windows"):
        mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, static_until_s=30.0)
    # taken whole anyway: an ARW orders of magnitude above the truth (0.0126 on z)
    whole = mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, whole_log=True, allow_motion=True)
    assert whole["imu"][0]["arw"][2] > 100 * PAPER_ARW[0][2]
    # an explicit window is used as it is, as with --to-s --allow-motion
    window = mimu.calibrate(
        sim.gyro, rate_hz=sim.rate_hz, static_until_s=30.0, allow_motion=True
    )
    assert window["imu"][0]["samples"] == 6_000


def test_calibrate_of_a_file_equals_the_arrays_and_the_cli(rest_then_motion, tmp_path):
    sim, csv = rest_then_motion
    mine = mimu.calibrate(str(csv), static_until_s=60.0)
    out = tmp_path / "cli.toml"
    cli_ok("calibrate", csv, "--to-s", "60", "-o", out)
    assert mine == mimu.read_calibration(out)
    # the arrays the file holds give the same calibration (but the source; the file states no
    # rate, so calibrate measures it from the stamps of the frames read: 200 Hz)
    log = mimu.read_log(csv)
    arrays = mimu.calibrate(log.gyro, rate_hz=mine["rate_hz"], t_s=log.t_s,
                            static_until_s=60.0)
    assert mine["rate_hz"] == pytest.approx(200.0, rel=1e-3)
    assert arrays.pop("source").startswith("arrays (24000 frames of 4 IMUs")
    mine.pop("source")
    assert arrays == mine


def test_calibrate_of_the_real_robot_equals_the_cli(tmp_path):
    # five real IMUs, their first 2 s (at rest), rotations from the Kalibr chain
    chain = data_path("multi-imu-5-robot", "kalibr_imu_chain_000-imu.yaml")
    imus = robot_imus()
    out = tmp_path / "robot.toml"
    args = ["calibrate"]
    for f in imus:
        args += ["--imu", f]
    cli_ok(*args, "--to-s", "2.0", "--kalibr-chain", chain, "-o", out)
    mine = mimu.calibrate(imus, static_until_s=2.0, kalibr=chain)
    assert mine == mimu.read_calibration(out)
    assert len(mine["imu"]) == 5
    for imu in mine["imu"]:
        assert np.all(np.isfinite(imu["bias"])) and np.all(np.isfinite(imu["arw"]))
        assert np.all(np.asarray(imu["arw"]) > 0)
        r = np.asarray(imu["rotation"])
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-6)
        assert "(Kalibr imu" in imu["name"]


def test_calibrate_with_sections_equals_the_cli(tmp_path):
    # the imucal session: six static poses given as sample-index sections
    log = data_path("single-imu-calibration-session", "example_ferraris_session.csv")
    listing = data_path("single-imu-calibration-session", "example_ferraris_session_list.json")
    poses = ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a"]
    out = tmp_path / "ferraris.toml"
    cli_ok("calibrate", log, "--rate-hz", "102.4", "--sections", listing,
           "--static", ",".join(poses), "-o", out)
    with open(listing) as f:
        sections = json.load(f)
    mine = mimu.calibrate(log, rate_hz=102.4,
                          sections={p: (sections[p]["start"], sections[p]["end"]) for p in poses})
    assert mine == mimu.read_calibration(out)
    assert mine["imu"][0]["samples"] == 3428
    assert np.all(np.isfinite(mine["imu"][0]["bias"]))


def test_write_then_read_is_the_same_dict_and_the_file_the_cli_writes(rest_then_motion, tmp_path):
    _, csv = rest_then_motion
    c = mimu.calibrate(csv, static_until_s=60.0)
    path = tmp_path / "c.toml"
    mimu.write_calibration(c, path)
    assert mimu.read_calibration(path) == c
    cli_path = tmp_path / "cli.toml"
    cli_ok("calibrate", csv, "--to-s", "60", "-o", cli_path)
    assert path.read_text() == cli_path.read_text()
    # numpy values in the dict are taken as well
    c2 = dict(c, imu=[dict(i, bias=np.asarray(i["bias"])) for i in c["imu"]])
    mimu.write_calibration(c2, path)
    assert mimu.read_calibration(path) == c


# --- fuse -----------------------------------------------------------------------------------

def test_fused_rate_is_closer_to_the_truth_than_any_single_imu(rest_then_motion):
    sim, _ = rest_then_motion
    c = mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, static_until_s=60.0)
    k_of = lambda t: np.round(t * sim.rate_hz).astype(int)  # noqa: E731
    for method in ["mmse-ufir", "mmse"]:
        t, fused = mimu.fuse(sim.gyro, c, rate_hz=sim.rate_hz, method=method)
        k = k_of(t)
        moving = t > 65.0
        truth = sim.truth[k][moving]
        rms_fused = np.sqrt(np.mean((fused[moving] - truth) ** 2))
        singles = [np.sqrt(np.mean((sim.gyro[k, i][moving] - c["imu"][i]["bias"] - truth) ** 2))
                   for i in range(4)]
        assert rms_fused < min(singles), (method, rms_fused, singles)
    # layer 1 alone averages 4 IMUs (noise / ~2); the UFIR layer over N = 30 samples far more
    assert rms_fused < 0.6 * min(singles)


@pytest.mark.parametrize("method, extra", [
    ("mmse-ufir", []), ("mmse", []), ("mean", []), ("kalman", []), ("imu:2", []),
    ("mmse-ufir", ["--fault-tolerant"]), ("mmse-ufir", ["--order", "2", "--horizon", "40", "--shift", "-5"]),
])
def test_fuse_equals_the_cli_on_the_same_log(rest_then_motion, tmp_path, method, extra):
    sim, csv = rest_then_motion
    calib = tmp_path / "c.toml"
    mimu.write_calibration(mimu.calibrate(csv, static_until_s=60.0), calib)
    out = tmp_path / "fused.csv"
    cli_ok("fuse", csv, "--calib", calib, "--method", method, *extra, "-o", out)
    t_cli, rows_cli = read_fused_csv(out)
    kw = dict(method=method, fault_tolerant="--fault-tolerant" in extra)
    if "--order" in extra:
        kw.update(K=2, N=40, p=-5)
    t_log, rows_log = mimu.fuse_log(csv, calib, **kw)
    np.testing.assert_array_equal(rows_log, rows_cli)
    np.testing.assert_allclose(t_log, t_cli, rtol=0, atol=1e-9)
    # the arrays of the same file, with its stamps, give the same rows
    log = mimu.read_log(csv)
    t_arr, rows_arr = mimu.fuse(log.gyro, str(calib), rate_hz=log.rate_hz,
                                t_s=log.t_ns * 1e-9, **kw)
    np.testing.assert_array_equal(rows_arr, rows_cli)
    np.testing.assert_allclose(t_arr, t_cli, rtol=0, atol=1e-9)


def test_fuse_of_the_real_robot_equals_the_cli(tmp_path):
    chain = data_path("multi-imu-5-robot", "kalibr_imu_chain_000-imu.yaml")
    imus = robot_imus()
    calib = tmp_path / "robot.toml"
    mimu.write_calibration(mimu.calibrate(imus, static_until_s=2.0, kalibr=chain), calib)
    args = ["fuse"]
    for f in imus:
        args += ["--imu", f]
    out = tmp_path / "fused.csv"
    # the rate only: fuse_log has no accelerometer columns
    cli_ok(*args, "--calib", calib, "--no-accel", "-o", out)
    t_cli, rows_cli = read_fused_csv(out)
    t, rows = mimu.fuse_log(imus, calib)
    assert len(rows) > 1000 and np.all(np.isfinite(rows))
    np.testing.assert_array_equal(rows, rows_cli)
    np.testing.assert_allclose(t, t_cli, rtol=0, atol=1e-6)


def test_fuse_leaves_out_invalid_frames_and_takes_nan_there(rest_then_motion):
    sim, _ = rest_then_motion
    c = mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, static_until_s=60.0)
    g = sim.gyro.copy()
    valid = np.ones(g.shape[:2], dtype=bool)
    g[100:200, 1, :] = np.nan
    valid[100:200, 1] = False
    t, fused = mimu.fuse(g, c, rate_hz=sim.rate_hz, valid=valid, method="mmse")
    assert len(t) == len(g) and np.all(np.isfinite(fused))
    valid[300:310, :] = False
    t, fused = mimu.fuse(g, c, rate_hz=sim.rate_hz, valid=valid, method="mmse")
    assert len(t) == len(g) - 10


def test_fuse_converts_a_calibration_in_the_other_unit_with_a_warning(rest_then_motion):
    sim, _ = rest_then_motion
    c = mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, static_until_s=60.0)
    t, deg = mimu.fuse(sim.gyro, c, rate_hz=sim.rate_hz, method="mmse")
    with pytest.warns(UserWarning, match="calibration in deg/s, log in rad/s"):
        t, rad = mimu.fuse(np.radians(sim.gyro), c, rate_hz=sim.rate_hz, method="mmse",
                           gyro_unit="rad/s")
    np.testing.assert_allclose(np.degrees(rad), deg, rtol=1e-9, atol=1e-9)


def test_gil_is_released_while_fusing(rest_then_motion):
    sim, _ = rest_then_motion
    c = mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, static_until_s=60.0)
    g = np.tile(sim.gyro, (10, 1, 1))
    assert_gil_released(lambda: mimu.fuse(g, c, rate_hz=sim.rate_hz))


# --- errors: Python exceptions with the CLI's messages, never a crash ----------------------

def test_rate_mismatch_names_both_rates_as_the_cli_does(rest_then_motion, tmp_path):
    sim, csv = rest_then_motion
    c = mimu.calibrate(sim.gyro, rate_hz=sim.rate_hz, static_until_s=60.0)
    with pytest.raises(ValueError, match=r"calibration is for 200 Hz .* at 100\.000000 Hz"):
        mimu.fuse(sim.gyro, c, rate_hz=100.0)
    # within 1 %: fine
    mimu.fuse(sim.gyro, c, rate_hz=201.0)
    # a log file: the same message as `mimu fuse`
    c100 = dict(c, rate_hz=100.0)
    calib = tmp_path / "c100.toml"
    mimu.write_calibration(c100, calib)
    with pytest.raises(ValueError) as e:
        mimu.fuse_log(csv, calib)
    assert "the calibration is for 100 Hz" in str(e.value) and "200.000000 Hz" in str(e.value)
    r = cli("fuse", csv, "--calib", calib, "-o", tmp_path / "x.csv")
    assert r.returncode != 0 and str(e.value) in r.stderr, (str(e.value), r.stderr)


def test_missing_files_raise_oserror_with_the_cli_message(tmp_path):
    missing = tmp_path / "nope.csv"
    with pytest.raises(FileNotFoundError) as e:
        mimu.calibrate(missing)
    r = cli("calibrate", missing, "-o", tmp_path / "c.toml")
    assert r.returncode != 0 and str(e.value) in r.stderr, (str(e.value), r.stderr)
    with pytest.raises(FileNotFoundError, match="nope.toml"):
        mimu.read_calibration(tmp_path / "nope.toml")
    with pytest.raises(FileNotFoundError, match="nope.toml"):
        mimu.fuse(np.zeros((10, 3)), tmp_path / "nope.toml", rate_hz=100.0)
    with pytest.raises(OSError):
        mimu.fuse_log(missing, good_calibration())
    with pytest.raises(FileNotFoundError):
        mimu.calibrate(tmp_path / "x.csv", kalibr=tmp_path / "chain.yaml")


def good_calibration(imus=1, rate_hz=100.0):
    return {"rate_hz": rate_hz, "gyro_unit": "deg/s",
            "imu": [{"index": i, "bias": [0.0, 0.0, 0.0], "arw": [0.01, 0.01, 0.01]}
                    for i in range(imus)]}


@pytest.mark.parametrize("gyro, message", [
    (np.zeros((100, 4)), r"shape \(frames, imus, 3\) or \(frames, 3\)"),
    (np.zeros((100, 2, 2)), r"shape"),
    (np.zeros(300), r"shape"),
    (np.zeros((100, 0, 3)), r"shape"),
])
def test_wrong_shapes(gyro, message):
    with pytest.raises(ValueError, match=message):
        mimu.calibrate(gyro, rate_hz=100.0)
    with pytest.raises(ValueError, match=message):
        mimu.fuse(gyro, good_calibration(), rate_hz=100.0)


def test_nan_and_bad_values():
    g = np.random.default_rng(0).standard_normal((2000, 2, 3))
    g[500, 1, 2] = np.nan
    with pytest.raises(ValueError, match=r"gyro\[500, 1, 2\] .* is NaN"):
        mimu.calibrate(g, rate_hz=100.0)
    with pytest.raises(ValueError, match=r"gyro\[500, 1, 2\]"):
        mimu.fuse(g, good_calibration(2), rate_hz=100.0)
    with pytest.raises(TypeError, match="real numbers"):
        mimu.calibrate(np.array([["a", "b", "c"]]), rate_hz=100.0)
    with pytest.raises(ValueError, match="arrays need rate_hz"):
        mimu.calibrate(np.zeros((100, 3)))
    with pytest.raises(ValueError, match="constant"):
        mimu.calibrate(np.zeros((5000, 3)), rate_hz=100.0)
    # a static window past the end of the data is an error that says so
    with pytest.raises(ValueError, match=r"--from-s 50 s is past the end of the log \(1.000 s long\)"):
        mimu.calibrate(g[:100, 0], rate_hz=100.0, static_from_s=50.0)
    # one that holds a single frame leaves too few samples
    with pytest.raises(ValueError, match="fewer than 2 static samples"):
        mimu.calibrate(g[:100, 0], rate_hz=100.0, static_from_s=0.99)
    with pytest.raises(ValueError, match="t_s has 3 times for 2000 frames"):
        mimu.calibrate(g[:, 0], rate_hz=100.0, t_s=[0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="not after"):
        mimu.calibrate(g[:3, 0], rate_hz=100.0, t_s=[0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"valid must have the shape \(2000, 2\)"):
        mimu.fuse(g, good_calibration(2), rate_hz=100.0, valid=np.ones((2000, 3), dtype=bool))


def test_bad_calibrations_and_options():
    g = np.random.default_rng(0).standard_normal((500, 2, 3))
    with pytest.raises(ValueError, match="the log has 2 IMUs but the calibration has 1"):
        mimu.fuse(g, good_calibration(1), rate_hz=100.0)
    bad = good_calibration(2)
    bad["imu"][1]["arw"] = [0.01, -1.0, 0.01]
    with pytest.raises(ValueError, match="arw .* must be positive"):
        mimu.fuse(g, bad, rate_hz=100.0)
    with pytest.raises(ValueError, match="missing field `rate_hz`"):
        mimu.write_calibration({"gyro_unit": "deg/s", "imu": []}, "/tmp/never-written.toml")
    with pytest.raises(ValueError, match="unknown variant `rpm`, expected `deg/s` or `rad/s`"):
        mimu.fuse(g, dict(good_calibration(2), gyro_unit="rpm"), rate_hz=100.0)
    with pytest.raises(TypeError, match="calibration must be a dict"):
        mimu.fuse(g, 42, rate_hz=100.0)
    with pytest.raises(ValueError, match="unknown method `best`"):
        mimu.fuse(g, good_calibration(2), rate_hz=100.0, method="best")
    with pytest.raises(ValueError, match="--order 0 --horizon 30"):
        mimu.fuse(g, good_calibration(2), rate_hz=100.0, K=0)
    with pytest.raises(ValueError, match="method imu:5"):
        mimu.fuse(g, good_calibration(2), rate_hz=100.0, method="imu:5")
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        mimu.calibrate("x.csv", colour="red")
    with pytest.raises(TypeError, match="for log files, not arrays"):
        mimu.calibrate(g, rate_hz=100.0, topics=["/imu"])
    with pytest.raises(ValueError, match="kalibr_imus, kalibr_map and kalibr_noise need kalibr"):
        mimu.calibrate(g, rate_hz=100.0, kalibr_noise=True)
    with pytest.raises(ValueError, match="not both"):
        mimu.calibrate(g, rate_hz=100.0, sections={"a": (0, 10)}, static_from_s=1.0)
    with pytest.raises(ValueError, match="section 'a' is empty"):
        mimu.calibrate(g, rate_hz=100.0, sections={"a": (10, 10)})
    with pytest.raises(ValueError, match="sections or whole_log, not both"):
        mimu.calibrate(g, rate_hz=100.0, sections={"a": (0, 10)}, whole_log=True)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="min_static_s .* must be a positive number"):
            mimu.calibrate(g, rate_hz=100.0, min_static_s=bad)
    with pytest.raises(ValueError, match="rate_hz -1 Hz must be a positive number"):
        mimu.fuse(g, good_calibration(2), rate_hz=-1.0)


def test_the_interpreter_survives_many_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(100):
            with pytest.raises(ValueError):
                mimu.fuse(np.full((50, 3), np.nan), good_calibration(), rate_hz=100.0)
    t, f = mimu.fuse(np.zeros((50, 3)), good_calibration(), rate_hz=100.0, method="mmse")
    assert f.shape == (50, 3) and np.all(f == 0.0)
