"""Type stubs of the compiled module mimu._mimu (see the docstrings for units and details)."""
from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Data = npt.ArrayLike
_Taus = Union[None, str, float, Sequence[float], npt.ArrayLike]
_F64 = npt.NDArray[np.float64]
_Quad = Tuple[_F64, _F64, _F64, _F64]
_Path = Union[str, "PathLike[str]"]

def adev(
    data: _Data, rate: float = 1.0, data_type: str = "phase", taus: _Taus = None, *,
    threads: Optional[int] = None,
) -> _Quad:
    """Allan deviation (allantools.adev): (taus [s], devs, errs = dev/sqrt(n), ns)."""
def oadev(
    data: _Data, rate: float = 1.0, data_type: str = "phase", taus: _Taus = None, *,
    threads: Optional[int] = None,
) -> _Quad:
    """Overlapping Allan deviation (allantools.oadev): (taus [s], devs, errs, ns)."""
def mdev(
    data: _Data, rate: float = 1.0, data_type: str = "phase", taus: _Taus = None, *,
    threads: Optional[int] = None,
) -> _Quad:
    """Modified Allan deviation (allantools.mdev): (taus [s], devs, errs, ns)."""
def tdev(
    data: _Data, rate: float = 1.0, data_type: str = "phase", taus: _Taus = None, *,
    threads: Optional[int] = None,
) -> _Quad:
    """Time deviation (allantools.tdev), in the phase unit: (taus [s], devs, errs, ns)."""
def hdev(
    data: _Data, rate: float = 1.0, data_type: str = "phase", taus: _Taus = None, *,
    threads: Optional[int] = None,
) -> _Quad:
    """Hadamard deviation (allantools.hdev): (taus [s], devs, errs, ns)."""
def ohdev(
    data: _Data, rate: float = 1.0, data_type: str = "phase", taus: _Taus = None, *,
    threads: Optional[int] = None,
) -> _Quad:
    """Overlapping Hadamard deviation (allantools.ohdev): (taus [s], devs, errs, ns)."""
def totdev(
    data: _Data, rate: float = 1.0, data_type: str = "phase", taus: _Taus = None, *,
    threads: Optional[int] = None,
) -> _Quad:
    """Total deviation (allantools.totdev): (taus [s], devs, errs, ns)."""

class Term:
    """One noise term: value with interval at the analysis' confidence, unit, or the reason there is none."""
    value: Optional[float]
    unit: str
    ci_low: Optional[float]
    ci_high: Optional[float]
    tau_s: Optional[float]
    reason: Optional[str]

class NoiseTerms:
    """The IEEE 952 noise terms of one method (``weighted_fit`` or ``slope_lines``)."""
    method: str
    arw: Term
    bias_instability: Term
    rrw: Term
    quantization: Term
    rate_ramp: Term

class Curve:
    """One deviation over its taus: arrays of equal length."""
    deviation: str
    m: npt.NDArray[np.int64]
    tau: _F64
    dev: _F64
    n: npt.NDArray[np.int64]
    alpha: npt.NDArray[np.int64]
    edf: _F64
    ci_low: _F64
    ci_high: _F64
    noise_id: List[str]
    def __len__(self) -> int: ...

class AllanResult:
    """The result of :func:`allan`."""
    name: str
    unit: str
    rate_hz: float
    samples: int
    phase_points: int
    data_type: str
    taus: str
    confidence: float
    deviations: Dict[str, Curve]
    noise: Optional[NoiseTerms]
    noise_slope_lines: Optional[NoiseTerms]
    noise_reason: Optional[str]
    discrete: Optional[Dict[str, Dict[str, Any]]]
    def to_json(self) -> str:
        """The channel object of ``mimu allan --json`` with data, taus and confidence."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` parsed."""

def allan(
    data: _Data,
    rate: float,
    data_type: str = "freq",
    devs: Union[None, str, Sequence[str]] = None,
    ci: float = 0.683,
    taus: Union[None, str, Sequence[float], npt.ArrayLike] = None,
    unit: Optional[str] = None,
    name: str = "value",
    threads: Optional[int] = None,
) -> AllanResult:
    """The analysis of ``mimu allan`` on one channel: deviations with bounds and noise terms."""

class Log:
    """A log in memory: t_ns [frames], gyro/accel [frames, imus, 3], valid [frames, imus]."""
    frames: int
    t_ns: npt.NDArray[np.int64]
    gyro: npt.NDArray[np.float64]
    accel: Optional[npt.NDArray[np.float64]]
    valid: npt.NDArray[np.bool_]
    imu_names: List[str]
    gyro_unit: str
    accel_unit: Optional[str]
    rate_hz: Optional[float]
    nominal_rate_hz: Optional[float]
    format: str
    time_note: Optional[str]
    notes: List[str]
    resampled: int
    invalid: int
    @property
    def t_s(self) -> _F64:
        """Seconds from the first frame."""
    def __len__(self) -> int: ...

def read_log(
    path: Union[_Path, Sequence[_Path]],
    *,
    gyro_unit: Optional[str] = None,
    rate_hz: Optional[float] = None,
    time_unit: Optional[str] = None,
    topics: Optional[Sequence[str]] = None,
    max_gap_s: Optional[float] = None,
    sync_tolerance_s: Optional[float] = None,
) -> Log:
    """Reads any log mimu reads (CSV, EuRoC, ROS 1/2 bags, MCAP, mimu binary log, OpenShoe)."""

Calibration = Dict[str, Any]
"""The calibration file's content: rate_hz, gyro_unit, arw_method, source, imu: [{index, bias,
arw, rrw, std, samples, name, rotation}] (bias, std in gyro_unit; arw gyro_unit*sqrt(s); rrw
gyro_unit/sqrt(s); rotation sensor -> body)."""

def calibrate(
    log: Union[_Path, Sequence[_Path], npt.ArrayLike],
    *,
    rate_hz: Optional[float] = None,
    gyro_unit: Optional[str] = None,
    static_from_s: Optional[float] = None,
    static_until_s: Optional[float] = None,
    sections: Optional[Dict[str, Tuple[int, int]]] = None,
    whole_log: bool = False,
    min_static_s: float = 2.0,
    kalibr: Optional[_Path] = None,
    kalibr_imus: Optional[Sequence[str]] = None,
    kalibr_map: Optional[Dict[str, str]] = None,
    kalibr_noise: bool = False,
    allow_motion: bool = False,
    t_s: Optional[npt.ArrayLike] = None,
    valid: Optional[npt.ArrayLike] = None,
    imu_names: Optional[Sequence[str]] = None,
    time_unit: Optional[str] = None,
    topics: Optional[Sequence[str]] = None,
    max_gap_s: Optional[float] = None,
    sync_tolerance_s: Optional[float] = None,
) -> Calibration:
    """``mimu calibrate`` over a log (path or per-IMU paths) or gyro arrays [frames, imus, 3]
    (or [frames, 3]; then rate_hz is needed): bias, ARW (Allan deviation at 1 s), RRW per IMU
    and axis, rotations from a Kalibr chain; the calibration TOML's content as a dict. Only the
    stretches at rest are used (found by a moving-variance test; a log in motion throughout is a
    ValueError) unless static_from_s / static_until_s, sections or whole_log=True say which."""
def read_calibration(path: _Path) -> Calibration:
    """Reads (and checks) a calibration TOML into the dict ``calibrate`` returns."""
def write_calibration(calibration: Calibration, path: _Path) -> None:
    """Writes the dict as the TOML ``mimu calibrate -o`` writes, after the file's checks."""

def fuse(
    gyro: npt.ArrayLike,
    calibration: Union[Calibration, _Path],
    *,
    rate_hz: float,
    method: str = "mmse-ufir",
    K: int = 1,
    N: int = 30,
    p: int = 0,
    fault_tolerant: bool = False,
    t_s: Optional[npt.ArrayLike] = None,
    valid: Optional[npt.ArrayLike] = None,
    gyro_unit: str = "deg/s",
) -> Tuple[_F64, _F64]:
    """``mimu fuse`` over arrays [frames, imus, 3]: (t_s [rows], fused body rate [rows, 3]).
    rate_hz more than 1 % from the calibration's raises ValueError naming both."""
def fuse_log(
    log: Union[_Path, Sequence[_Path]],
    calibration: Union[Calibration, _Path],
    *,
    method: str = "mmse-ufir",
    K: int = 1,
    N: int = 30,
    p: int = 0,
    fault_tolerant: bool = False,
    gyro_unit: Optional[str] = None,
    rate_hz: Optional[float] = None,
    time_unit: Optional[str] = None,
    topics: Optional[Sequence[str]] = None,
    max_gap_s: Optional[float] = None,
    sync_tolerance_s: Optional[float] = None,
) -> Tuple[_F64, _F64]:
    """``mimu fuse LOG --calib C``: the same rows as the CLI's CSV (t in the log's seconds)."""

class Ufir:
    """The polynomial UFIR filter: K states (order), horizon N, shift p."""
    def __init__(self, order: int = 1, horizon: int = 30, shift: int = 0) -> None: ...
    @property
    def order(self) -> int: ...
    @property
    def horizon(self) -> int: ...
    @property
    def shift(self) -> int: ...
    @property
    def npg(self) -> float:
        """Noise power gain of the full-horizon filter."""
    def filter(self, x: npt.ArrayLike) -> _F64:
        """Filters a 1-D array or each column of a 2-D array, row n = estimate for time n."""
    def step(self, x: Union[float, npt.ArrayLike]) -> Any:
        """Pushes one sample (float or one per channel); returns the estimate for time n + p."""
    def reset(self) -> None:
        """Forgets the streaming state."""

class Simulation:
    """A simulated log: t_s, t_ns [frames], gyro [frames, imus, 3] deg/s, truth [frames, 3]."""
    frames: int
    t_s: _F64
    t_ns: npt.NDArray[np.int64]
    gyro: _F64
    truth: _F64
    imu_names: List[str]
    gyro_unit: str
    rate_hz: float
    seed: int
    saturated: List[int]
    def to_csv(self, path: _Path, decimals: int = 6) -> None:
        """Writes the mimu array CSV (what ``mimu simulate -o x.csv`` writes)."""
    def __len__(self) -> int: ...

def simulate(
    duration: float,
    preset: str = "paper",
    rate: Optional[float] = None,
    seed: int = 0,
    profile: str = "static",
    config: Optional[_Path] = None,
) -> Simulation:
    """Simulates an array of MEMS gyros (seeded)."""
