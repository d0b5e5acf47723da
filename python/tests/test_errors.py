"""Bad input raises a Python exception with mimu's message, never crashes the interpreter."""
import numpy as np
import pytest

import mimu

FUNCS = [mimu.adev, mimu.oadev, mimu.mdev, mimu.tdev, mimu.hdev, mimu.ohdev, mimu.totdev]
IDS = [f.__name__ for f in FUNCS]


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
@pytest.mark.parametrize("data_type", ["phase", "freq"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_not_finite(f, data_type, bad):
    y = np.arange(100.0)
    y[37] = bad
    with pytest.raises(ValueError, match=f"sample 37 is {'NaN' if np.isnan(bad) else ''}"):
        f(y, data_type=data_type)


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
@pytest.mark.parametrize("data", [[], np.array([]), np.zeros(0, dtype=np.float32)])
def test_empty(f, data):
    with pytest.raises(ValueError, match="0 phase points"):
        f(data)


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
def test_too_short(f):
    with pytest.raises(ValueError, match="no tau can be computed"):
        f([1.0, 2.0])


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
@pytest.mark.parametrize("data", [np.ones((10, 2)), np.ones((2, 3, 4)), np.float64(3.0)])
def test_wrong_ndim(f, data):
    with pytest.raises(ValueError, match="one-dimensional"):
        f(data)


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
@pytest.mark.parametrize("data", [np.array(["1", "2", "3"]), np.ones(10, dtype=complex),
                                  np.array([1, None, 3], dtype=object), np.ones(5, dtype=bool),
                                  "12345", [1.0, "x"]])
def test_wrong_dtype(f, data):
    with pytest.raises(TypeError, match="real numbers|not a string"):
        f(data)


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
def test_unknown_taus_string(f):
    with pytest.raises(ValueError, match="taus 'weekly' is not all, octave, decade, log10"):
        f(np.arange(100.0), taus="weekly")


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
def test_bad_data_type(f):
    with pytest.raises(ValueError, match="data_type 'voltage' is not rate, freq or phase"):
        f(np.arange(100.0), data_type="voltage")


@pytest.mark.parametrize("f", FUNCS, ids=IDS)
@pytest.mark.parametrize("rate", [0.0, -2.0, float("nan")])
def test_bad_rate(f, rate):
    with pytest.raises(ValueError, match="is not a positive finite number"):
        f(np.arange(100.0), rate=rate)


def test_taus_of_the_wrong_type():
    with pytest.raises(TypeError, match="taus must be"):
        mimu.oadev(np.arange(100.0), taus=[b"x"])
    with pytest.raises(TypeError):
        mimu.oadev(np.arange(100.0), rate="fast")


def test_interpreter_survives_many_errors():
    for _ in range(200):
        with pytest.raises(ValueError):
            mimu.oadev([np.nan] * 10)
    assert len(mimu.oadev(np.arange(100.0))[0]) > 0
