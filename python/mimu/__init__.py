"""mimu: arrays of MEMS IMUs, from Python.

- ``adev, oadev, mdev, tdev, hdev, ohdev, totdev``: drop-in replacements of allantools'
  functions (same signature, same ``(taus, devs, errs, ns)``), computed by mimu's Rust core;
- ``allan``: the full analysis of ``mimu allan`` (confidence intervals, noise type, IEEE 952
  noise terms with intervals and units);
- ``read_log``: any log ``mimu`` reads (CSV of any tool, EuRoC, ROS 1/2 bags, MCAP, the mimu
  binary log, OpenShoe packets) as numpy arrays;
- ``calibrate``: ``mimu calibrate`` (bias, ARW, RRW per IMU and axis from a static log or
  arrays, rotations from a Kalibr chain), the calibration as a dict; ``read_calibration`` and
  ``write_calibration`` for its TOML file;
- ``fuse`` and ``fuse_log``: ``mimu fuse``, the fusion pipeline (bias, rotation, MMSE fuser,
  UFIR filter) over arrays or a log;
- ``Ufir``: the polynomial UFIR filter, offline (time-aligned) and streaming;
- ``simulate``: the seeded simulator of gyro arrays.

Every computation runs with the GIL released; contiguous float64 input is read in place. The
deviation functions and ``allan`` take ``threads=`` (None: ``MIMU_THREADS``, else every core).
"""
from ._mimu import (
    AllanResult,
    Curve,
    Log,
    NoiseTerms,
    Simulation,
    Term,
    Ufir,
    __version__,
    adev,
    allan,
    calibrate,
    fuse,
    fuse_log,
    hdev,
    mdev,
    oadev,
    ohdev,
    read_calibration,
    read_log,
    simulate,
    tdev,
    totdev,
    write_calibration,
)

__all__ = [
    "AllanResult",
    "Curve",
    "Log",
    "NoiseTerms",
    "Simulation",
    "Term",
    "Ufir",
    "__version__",
    "adev",
    "allan",
    "calibrate",
    "fuse",
    "fuse_log",
    "hdev",
    "mdev",
    "oadev",
    "ohdev",
    "read_calibration",
    "read_log",
    "simulate",
    "tdev",
    "totdev",
    "write_calibration",
]
