"""mimu's allantools drop-in against allantools itself: every deviation, phase and frequency
data, every form of `taus`; deviations and errors to 1e-9 relative, taus and ns exactly (values
and dtype)."""
import allantools
import numpy as np
import pytest

import mimu
from conftest import assert_gil_released

DEVS = ["adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"]
TAUS = {
    "none": None,
    "empty-list": [],
    "all": "all",
    "octave": "octave",
    "decade": "decade",
    "log10": "log10",
    # duplicates after rounding, half-way values (numpy rounds half to even), out of range,
    # zero and negative taus: allantools drops those silently, so does mimu
    "array": np.array([0.25, 0.5, 0.75, 1.0, 1.25, 2.5, 3.5, 7.0, 10.0, 33.3, 100.0, 1e6, 0.0, -1.0]),
    "list": [3.0, 1.0, 3.0, 8],
    "scalar": 2.0,
}


def check_same(at, mine, label):
    at_taus, at_dev, at_err, at_n = at
    taus, dev, err, n = mine
    assert isinstance(taus, np.ndarray) and isinstance(n, np.ndarray)
    np.testing.assert_array_equal(taus, at_taus, err_msg=f"{label}: taus")
    np.testing.assert_array_equal(n, at_n, err_msg=f"{label}: ns")
    assert taus.dtype == at_taus.dtype and n.dtype == np.asarray(at_n).dtype, label
    assert len(dev) == len(at_dev) > 0, label
    np.testing.assert_allclose(dev, at_dev, rtol=1e-9, atol=0, err_msg=f"{label}: devs")
    np.testing.assert_allclose(err, at_err, rtol=1e-9, atol=0, err_msg=f"{label}: errs")


@pytest.mark.parametrize("name", DEVS)
@pytest.mark.parametrize("taus", list(TAUS), ids=list(TAUS))
@pytest.mark.parametrize("data_type", ["phase", "freq"])
def test_phase_dat_every_taus_form(phase_dat, name, taus, data_type):
    # PHASE.DAT as phase, and the same numbers read as frequency; rate 2 Hz so that tau != m
    rate = 2.0
    at = getattr(allantools, name)(phase_dat, rate=rate, data_type=data_type, taus=TAUS[taus])
    mine = getattr(mimu, name)(phase_dat, rate=rate, data_type=data_type, taus=TAUS[taus])
    check_same(at, mine, f"{name} {data_type} taus={taus}")


@pytest.mark.parametrize("name", DEVS)
@pytest.mark.parametrize("taus", ["octave", "decade", "array"])
def test_nbs14_freq(nbs14, name, taus):
    t = TAUS[taus] if taus != "array" else np.array([1, 2, 5, 10, 20, 50, 100, 200, 333, 499.0])
    at = getattr(allantools, name)(nbs14, rate=1.0, data_type="freq", taus=t)
    check_same(at, getattr(mimu, name)(nbs14, rate=1.0, data_type="freq", taus=t), f"{name} nbs14 {taus}")


@pytest.mark.parametrize("name", DEVS)
@pytest.mark.parametrize("data_type", ["phase", "freq"])
def test_gyro_log_log_spaced_taus(gyro_rate, name, data_type):
    # a gyro-like log at 100 Hz with ~40 log-spaced taus, as a user passes them
    rate = 100.0
    taus = np.logspace(-2, np.log10(len(gyro_rate) / rate / 3), 40)
    at = getattr(allantools, name)(gyro_rate, rate=rate, data_type=data_type, taus=taus)
    mine = getattr(mimu, name)(gyro_rate, rate=rate, data_type=data_type, taus=taus)
    check_same(at, mine, f"{name} gyro {data_type}")


@pytest.mark.parametrize("name", DEVS)
@pytest.mark.parametrize("n", [4, 5, 16, 17, 33])
@pytest.mark.parametrize("data_type", ["phase", "freq"])
def test_short_logs_and_the_last_m(name, n, data_type):
    # short series reach every limit: m = N - 1 (TOTDEV keeps it), n = 1 points dropped,
    # octave reaching 2^k = N - 1 for frequency data of 2^k samples
    rng = np.random.default_rng(n)
    y = rng.standard_normal(n)
    for taus in ("all", "octave", "decade"):
        try:
            at = getattr(allantools, name)(y, rate=1.0, data_type=data_type, taus=taus)
        except UserWarning:
            # allantools: "nothing remains"; mimu says so as a ValueError
            with pytest.raises(ValueError, match="no tau can be computed"):
                getattr(mimu, name)(y, rate=1.0, data_type=data_type, taus=taus)
            continue
        check_same(at, getattr(mimu, name)(y, rate=1.0, data_type=data_type, taus=taus),
                   f"{name} n={n} {data_type} {taus}")


def test_default_arguments_are_allantools(phase_dat):
    # rate=1.0, data_type="phase", taus=None (octave), positionally and by keyword
    check_same(allantools.oadev(phase_dat), mimu.oadev(phase_dat), "defaults")
    check_same(allantools.adev(phase_dat, 1.0, "phase", "decade"),
               mimu.adev(phase_dat, 1.0, "phase", "decade"), "positional")


def test_inputs_that_are_not_float64_arrays(phase_dat):
    # lists, integers, float32 and strided views give the same numbers as the float64 array
    ref = mimu.oadev(phase_dat, taus="octave")
    ints = np.round(phase_dat * 1000).astype(np.int64)
    check_same(allantools.oadev(ints, taus="octave"), mimu.oadev(ints, taus="octave"), "int64")
    check_same(ref, mimu.oadev(list(phase_dat), taus="octave"), "list")
    strided = np.repeat(phase_dat, 2)[::2]
    assert not strided.flags["C_CONTIGUOUS"] or strided.base is not None
    check_same(ref, mimu.oadev(strided, taus="octave"), "strided view")
    f32 = phase_dat.astype(np.float32)
    check_same(allantools.oadev(f32.astype(np.float64), taus="octave"),
               mimu.oadev(f32, taus="octave"), "float32")


def test_input_is_not_modified(gyro_rate):
    y = gyro_rate.copy()
    mimu.oadev(y, rate=100.0, data_type="freq")
    mimu.totdev(y, rate=100.0, data_type="phase")
    np.testing.assert_array_equal(y, gyro_rate)


def test_help_explains_units():
    doc = mimu.oadev.__doc__
    assert "Overlapping Allan deviation" in doc
    assert "seconds" in doc and "unit" in doc and "rate" in doc
    assert "data, rate=1.0, data_type=" in mimu.oadev.__text_signature__


def test_gil_is_released_during_the_computation():
    # a Python thread keeps running while mimu computes on another thread
    y = np.random.default_rng(3).standard_normal(2_000_000)

    def work():
        for _ in range(3):
            mimu.oadev(y, rate=100.0, data_type="freq", taus="octave")
            mimu.mdev(y, rate=100.0, data_type="freq", taus="decade")

    assert_gil_released(work)


@pytest.mark.parametrize("f", [mimu.adev, mimu.oadev, mimu.mdev, mimu.tdev, mimu.hdev,
                               mimu.ohdev, mimu.totdev], ids=lambda f: f.__name__)
def test_any_number_of_threads_gives_the_same_numbers_to_the_bit(f):
    # long enough that the work is spread (over 2^20 terms), taus in every schedule
    y = np.random.default_rng(5).standard_normal(400_000)
    taus = np.unique(np.round(np.logspace(0, np.log10(len(y) // 4), 40))) / 100.0
    one = f(y, rate=100.0, data_type="freq", taus=taus, threads=1)
    for threads in (2, 3, None):
        many = f(y, rate=100.0, data_type="freq", taus=taus, threads=threads)
        for a, b in zip(one, many):
            np.testing.assert_array_equal(a, b)


def test_threads_must_be_positive():
    for bad in (0, -2):
        with pytest.raises(ValueError, match="threads .* must be a positive number"):
            mimu.oadev(np.arange(100.0), threads=bad)
    with pytest.raises(TypeError):
        mimu.oadev(np.arange(100.0), threads="all")


def test_float64_input_is_read_in_place_without_a_copy():
    # numpy reports its allocations to tracemalloc: phase data in a contiguous float64 array
    # allocate nothing of their size; frequency data one phase array (N + 1 points), no copy of
    # the input; other layouts one conversion (numpy.ascontiguousarray), as documented
    import tracemalloc
    x = np.cumsum(np.random.default_rng(1).standard_normal(2_000_000))

    def peak(data, kind):
        tracemalloc.start()
        try:
            mimu.oadev(data, rate=100.0, data_type=kind, taus="octave")
            return tracemalloc.get_traced_memory()[1] / x.nbytes
        finally:
            tracemalloc.stop()

    assert peak(x, "phase") < 0.01
    assert 0.99 < peak(x, "freq") < 1.01
    assert 0.99 < peak(x.astype(np.float32), "phase") < 1.01
    assert 0.99 < peak(x[::-1], "phase") < 1.01
