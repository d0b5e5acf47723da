"""Shared paths and data of the mimu Python tests."""
import os
import threading

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "tests", "data")


def data_path(*parts):
    """A file of tests/data; a missing file fails the test (it never skips)."""
    p = os.path.join(DATA, *parts)
    assert os.path.exists(p), f"test data missing: {p}"
    return p


@pytest.fixture(scope="session")
def phase_dat():
    """Stable32's PHASE.DAT (1001 phase points)."""
    return np.loadtxt(data_path("stable32", "phasedat", "PHASE.DAT"), comments="#")


@pytest.fixture(scope="session")
def nbs14():
    """NBS14, 1000 fractional-frequency points."""
    return np.loadtxt(data_path("stable32", "nbs14", "nbs14_1000_freq.txt"), comments="#")


@pytest.fixture(scope="session")
def gyro_rate():
    """A seeded gyro-like rate log: bias + white + random walk, 20 000 samples at 100 Hz."""
    rng = np.random.default_rng(2024)
    n = 20_000
    return 0.5 + 0.1 * rng.standard_normal(n) + np.cumsum(rng.standard_normal(n)) * 3e-4


def assert_gil_released(work):
    """Runs `work()` while a Python thread counts: the count moves on only if mimu releases the
    GIL while it computes."""
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)

    t = threading.Thread(target=count)
    t.start()
    try:
        start = len(ticks)
        work()
        progressed = len(ticks) - start
    finally:
        done.set()
        t.join()
    assert progressed > 1000, progressed
