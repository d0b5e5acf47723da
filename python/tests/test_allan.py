"""mimu.allan against `mimu allan --json` on the same samples: the same deviations, bounds,
noise types and noise terms, key for key (the binding builds the JSON from mimu-allan's types as
the CLI does). Needs the CLI built (target/release/mimu: scripts/test.d/40-python.sh builds it)."""
import json
import os
import subprocess

import numpy as np
import pytest

import mimu
from conftest import ROOT

MIMU = os.path.join(ROOT, "target", "release", "mimu")


def cli(path, *args):
    assert os.path.exists(MIMU), f"{MIMU} missing: cargo build --release -p mimu-cli"
    out = subprocess.run([MIMU, "allan", str(path), "--json", "-", *args], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


@pytest.mark.parametrize("kind", ["rate", "phase"])
@pytest.mark.parametrize("taus", ["per-decade:20", "octave", "decade", "0.01,0.1,1,10"])
def test_same_content_as_the_cli(tmp_path, gyro_rate, kind, taus):
    path = tmp_path / "y.txt"
    np.savetxt(path, gyro_rate, fmt="%.17g")
    devs = "oadev,adev,mdev,hdev,ohdev,tdev,totdev"
    doc = cli(path, "--rate", "100", "--data", kind, "--taus", taus, "--dev", devs, "--ci", "0.9")
    r = mimu.allan(gyro_rate, 100.0, data_type=kind, devs=devs.split(","), ci=0.9, taus=taus)
    mine = r.to_dict()
    for key in ("data", "taus", "confidence"):
        assert mine.pop(key) == doc[key], key
    assert mine == doc["channels"][0]
    # the arrays say the same as the JSON
    for name, points in doc["channels"][0]["deviations"].items():
        c = r.deviations[name]
        assert c.deviation == name and len(c) == len(points)
        np.testing.assert_array_equal(c.m, [p["m"] for p in points])
        np.testing.assert_array_equal(c.n, [p["n"] for p in points])
        np.testing.assert_array_equal(c.alpha, [p["alpha"] for p in points])
        for field, key in (("tau", "tau_s"), ("dev", "dev"), ("ci_low", "ci_low"),
                           ("ci_high", "ci_high"), ("edf", "edf")):
            np.testing.assert_array_equal(getattr(c, field), [p[key] for p in points])
        assert c.noise_id == [p["noise_id"] for p in points]
    if kind == "rate":
        for attr, key in (("noise", "noise"), ("noise_slope_lines", "noise_slope_lines")):
            terms = getattr(r, attr)
            for t in ("arw", "bias_instability", "rrw", "quantization", "rate_ramp"):
                j = doc["channels"][0][key][t]
                term = getattr(terms, t)
                assert (term.value, term.ci_low, term.ci_high, term.unit, term.tau_s) == \
                    (j["value"], j["ci_low"], j["ci_high"], j["unit"], j["tau_s"])
                assert term.reason == j.get("reason")
        assert r.discrete == doc["channels"][0]["discrete"]
        assert r.noise_reason is None
    else:
        assert r.noise is None and r.noise_reason == doc["channels"][0]["noise"]["reason"]


def test_noise_terms_of_a_known_gyro():
    # the paper preset: ARW 0.0108 deg/sqrt(s) on imu0 x; 1 h at 200 Hz
    sim = mimu.simulate(3600.0, seed=5)
    r = mimu.allan(sim.gyro[:, 0, 0], sim.rate_hz)
    arw = r.noise.arw
    assert arw.unit == "deg/sqrt(s)" and arw.ci_low < arw.value < arw.ci_high
    assert arw.value == pytest.approx(0.0108, rel=0.05)
    assert r.noise.rrw.unit == "deg/s/sqrt(s)" and r.noise.bias_instability.unit == "deg/s"
    assert "ARW" not in repr(r) and "oadev" in repr(r)


def test_units_follow_the_unit_argument(gyro_rate):
    r = mimu.allan(gyro_rate, 100.0, unit="rad/s")
    assert r.unit == "rad/s" and r.noise.arw.unit == "rad/sqrt(s)"


def test_devs_as_a_comma_string_and_deduplicated(gyro_rate):
    r = mimu.allan(gyro_rate, 100.0, devs="adev,oadev,adev", taus="octave")
    assert list(r.deviations) == ["adev", "oadev"]


def test_explicit_taus_array(gyro_rate):
    r = mimu.allan(gyro_rate, 100.0, taus=np.array([0.01, 0.1, 1.0]))
    np.testing.assert_array_equal(r.deviations["oadev"].m, [1, 10, 100])


@pytest.mark.parametrize("kw, exc, message", [
    (dict(ci=1.5), ValueError, "ci 1.5 must be between 0 and 1"),
    (dict(devs=["foo"]), ValueError, "'foo' is not one of oadev"),
    (dict(devs=3), TypeError, "devs must be"),
    (dict(taus="weekly"), ValueError, "'weekly' is not octave, decade, all, per-decade:K"),
    (dict(taus=[-1.0]), ValueError, "positive"),
    (dict(taus=[1e6]), ValueError, "cannot be computed: tau 1000000 s"),
    (dict(data_type="voltage"), ValueError, "data_type 'voltage' is not rate, freq or phase"),
])
def test_bad_arguments(gyro_rate, kw, exc, message):
    with pytest.raises(exc, match=message):
        mimu.allan(gyro_rate, 100.0, **kw)


@pytest.mark.parametrize("rate", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_rate(gyro_rate, rate):
    with pytest.raises(ValueError, match="must be a positive number"):
        mimu.allan(gyro_rate, rate)


def test_threads_give_the_same_result(gyro_rate):
    one = mimu.allan(gyro_rate, 100.0, devs="oadev,mdev,ohdev", threads=1).to_dict()
    assert mimu.allan(gyro_rate, 100.0, devs="oadev,mdev,ohdev", threads=3).to_dict() == one
    with pytest.raises(ValueError, match="threads 0"):
        mimu.allan(gyro_rate, 100.0, threads=0)
