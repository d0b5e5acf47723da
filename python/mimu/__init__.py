"""mimu: arrays of MEMS IMUs.

- ``adev, oadev, mdev, tdev, hdev, ohdev, totdev``: drop-in replacements of allantools'
  functions (same signature, same ``(taus, devs, errs, ns)``), computed by mimu's Rust core;
- ``allan``: the full analysis of ``mimu allan`` (confidence intervals, noise type, IEEE 952
  noise terms with intervals and units);
- ``read_log``: any log ``mimu`` reads (CSV of any tool, EuRoC, ROS 1/2 bags, MCAP, mimu binary
  log, OpenShoe packets) as numpy arrays;
- ``Ufir``: the polynomial UFIR filter, offline and streaming;
- ``simulate``: the seeded simulator of gyro arrays.
"""
from ._mimu import (
    __version__,
    adev,
    oadev,
    mdev,
    tdev,
    hdev,
    ohdev,
    totdev,
)

__all__ = [
    "__version__",
    "adev",
    "oadev",
    "mdev",
    "tdev",
    "hdev",
    "ohdev",
    "totdev",
]
