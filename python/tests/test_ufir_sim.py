"""mimu.Ufir (offline time-aligned filter and streaming step) and mimu.simulate."""
import numpy as np
import pytest

import mimu


def test_filter_keeps_polynomials_of_its_order():
    n = np.arange(200.0)
    for order, y in ((1, 3.0 + 0 * n), (2, 1.0 + 0.5 * n), (3, 2.0 - 0.1 * n + 0.01 * n * n)):
        for shift in (0, -5, 3):
            out = mimu.Ufir(order, 20, shift).filter(y)
            assert out.shape == y.shape and out.dtype == np.float64
            np.testing.assert_allclose(out, y, rtol=0, atol=1e-8 * np.abs(y).max())


def test_filter_2d_filters_each_column_alone():
    rng = np.random.default_rng(0)
    y = rng.standard_normal((500, 3))
    f = mimu.Ufir(2, 25, -3)
    out = f.filter(y)
    assert out.shape == (500, 3)
    for c in range(3):
        np.testing.assert_array_equal(out[:, c], f.filter(y[:, c]))
    # a Fortran-ordered or strided input gives the same numbers
    np.testing.assert_array_equal(f.filter(np.asfortranarray(y)), out)


def test_moving_average_and_noise_gain():
    rng = np.random.default_rng(1)
    y = rng.standard_normal(10_000)
    f = mimu.Ufir(1, 30, 0)
    out = f.filter(y)
    np.testing.assert_allclose(out[29:], np.convolve(y, np.ones(30) / 30, mode="valid"), atol=1e-12)
    assert f.npg == pytest.approx(1 / 30)
    assert (f.order, f.horizon, f.shift) == (1, 30, 0)


def test_step_equals_the_streaming_filter_and_scalar_or_vector():
    rng = np.random.default_rng(2)
    y = rng.standard_normal(300)
    f = mimu.Ufir(2, 40, 0)
    stream = np.array([f.step(v) for v in y])
    # with p = 0 the streaming estimate for time n is the aligned row n
    np.testing.assert_allclose(stream, mimu.Ufir(2, 40, 0).filter(y), atol=1e-10)
    g = mimu.Ufir(2, 40, 0)
    v = np.array([g.step(np.array([a, -a])) for a in y])
    assert v.shape == (300, 2)
    np.testing.assert_allclose(v[:, 0], stream, atol=0)
    np.testing.assert_allclose(v[:, 1], -stream, atol=1e-12)
    with pytest.raises(ValueError, match="channel"):
        g.step(1.0)
    g.reset()
    assert isinstance(g.step(1.0), float)


@pytest.mark.parametrize("args, message", [
    ((0, 10, 0), "order K = 0"),
    ((2, 2, 0), "horizon N = 2 must be larger"),
    ((1, 10, -10), "shift p = -10"),
])
def test_bad_filter(args, message):
    with pytest.raises(ValueError, match=message):
        mimu.Ufir(*args)


def test_filter_bad_input():
    f = mimu.Ufir()
    with pytest.raises(ValueError, match="not a finite number"):
        f.filter([1.0, np.nan])
    with pytest.raises(ValueError, match="1-D or 2-D"):
        f.filter(np.ones((2, 2, 2)))
    with pytest.raises(TypeError):
        f.filter(["a"])
    with pytest.raises(ValueError, match="not a finite number"):
        f.step(float("inf"))


def test_simulate_paper_preset():
    s = mimu.simulate(5.0, seed=7)
    assert (s.frames, s.rate_hz, s.imu_names) == (1000, 200.0, ["imu0", "imu1", "imu2", "imu3"])
    assert s.gyro.shape == (1000, 4, 3) and s.truth.shape == (1000, 3)
    np.testing.assert_array_equal(s.t_ns, np.arange(1000) * 5_000_000)
    np.testing.assert_allclose(s.t_s, np.arange(1000) / 200.0)
    # quantized at 1/16.4 deg/s
    c = s.gyro * 16.4
    np.testing.assert_allclose(c, np.round(c), atol=1e-9)
    # seeded: the same arguments give the same numbers, another seed others
    np.testing.assert_array_equal(mimu.simulate(5.0, seed=7).gyro, s.gyro)
    assert not np.array_equal(mimu.simulate(5.0, seed=8).gyro, s.gyro)


def test_simulate_profile_and_rate():
    s = mimu.simulate(2.0, rate=100.0, profile="rate:90", seed=1)
    assert s.frames == 200
    np.testing.assert_allclose(s.truth[:, 2], 90.0)
    assert abs(s.gyro[:, 1, 2].mean() - (90.0 - 0.52)) < 0.05


@pytest.mark.parametrize("kw, exc, message", [
    (dict(duration=-1.0), ValueError, "not a positive duration"),
    (dict(duration=1.0, preset="nope"), ValueError, "unknown preset `nope`"),
    (dict(duration=1.0, profile="spin"), ValueError, "invalid motion profile `spin`"),
    (dict(duration=1.0, rate=0.0), ValueError, "rate_hz"),
    (dict(duration=1.0, config="/nonexistent.toml"), FileNotFoundError, "nonexistent.toml"),
])
def test_simulate_bad_arguments(kw, exc, message):
    with pytest.raises(exc, match=message):
        mimu.simulate(**kw)
