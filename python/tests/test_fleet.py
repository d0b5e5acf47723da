"""examples/fleet_dask.py on 8 small simulated logs with a LocalCluster of 2 workers: one row
per log, IMU and axis, ARW near the simulator's, every interval around its value; a broken log
is a row with its error."""
import csv
import importlib.util
import os

import pytest

import mimu
from conftest import ROOT

spec = importlib.util.spec_from_file_location("fleet_dask", os.path.join(ROOT, "examples", "fleet_dask.py"))
fleet = importlib.util.module_from_spec(spec)
spec.loader.exec_module(fleet)

# the paper preset's Table 1 ARW of imu0, deg/sqrt(s)
ARW_IMU0 = {"x": 0.0108, "y": 0.0107, "z": 0.0126}


@pytest.fixture(scope="module")
def fleet_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet")
    for k in range(8):
        mimu.simulate(120.0, seed=100 + k).to_csv(d / f"sensor{k}.csv")
    return d


@pytest.mark.parametrize("threads", [False, True], ids=["processes", "threads"])
def test_fleet_table(fleet_dir, tmp_path, threads):
    out = tmp_path / "fleet.csv"
    rows = fleet.run(str(fleet_dir), str(out), workers=2, threads=threads)
    with open(out) as f:
        table = list(csv.DictReader(f))
    assert len(rows) == len(table) == 8 * 4 * 3
    assert list(table[0]) == fleet.COLUMNS
    assert sorted({r["log"] for r in table}) == [f"sensor{k}.csv" for k in range(8)]
    for r in table:
        assert r["error"] == "" and r["unit"] == "deg/s" and int(r["samples"]) == 24000
        assert r["arw_unit"] == "deg/sqrt(s)" and r["rrw_unit"] == "deg/s/sqrt(s)"
        assert r["bias_instability_unit"] == "deg/s"
        arw, lo, hi = float(r["arw"]), float(r["arw_ci_low"]), float(r["arw_ci_high"])
        assert lo < arw < hi
        if r["imu"] == "imu0":
            assert arw == pytest.approx(ARW_IMU0[r["axis"]], rel=0.1)


def test_fleet_broken_log_is_a_row(tmp_path):
    d = tmp_path / "logs"
    d.mkdir()
    mimu.simulate(30.0, seed=1).to_csv(d / "good.csv")
    (d / "broken.csv").write_text("t,gx\n0,1\n")
    out = tmp_path / "fleet.csv"
    rows = fleet.run(str(d), str(out), workers=2, threads=True)
    bad = [r for r in rows if r.get("error")]
    assert len(bad) == 1 and bad[0]["log"] == "broken.csv" and "broken.csv" in bad[0]["error"]
    assert fleet.main([str(d), "-o", str(out), "--threads"]) == 1
