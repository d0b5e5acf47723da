//! `mimu.simulate`: the seeded array simulator of `mimu_sim`, as `mimu simulate` runs it, into
//! numpy arrays (and, on request, the mimu array CSV the CLI writes).
use std::path::PathBuf;

use mimu_sim::output::ArrayCsvWriter;
use mimu_sim::{ArrayConfig, ArraySimulator, Block, ProfileSpec};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;

use crate::errors::Error;

/// A simulated log: `t_s[frames]`, `gyro[frames, imus, 3]` in deg/s (sensor frame, quantized),
/// `truth[frames, 3]` (the true body rate, deg/s).
#[pyclass(frozen, module = "mimu", get_all)]
#[derive(Debug)]
pub struct Simulation {
    /// Number of frames.
    pub frames: usize,
    /// Nominal sample times, s (frame k at k / rate_hz).
    pub t_s: Py<PyArray1<f64>>,
    /// The same times in integer nanoseconds, round(k * 1e9 / rate_hz).
    pub t_ns: Py<PyArray1<i64>>,
    /// Each sensor's output, deg/s, sensor frame: [frames, imus, 3].
    pub gyro: Py<PyArray3<f64>>,
    /// The true body rate, deg/s: [frames, 3].
    pub truth: Py<PyArray2<f64>>,
    /// `imu0`, `imu1`, ...
    pub imu_names: Vec<String>,
    /// Always `deg/s`.
    pub gyro_unit: String,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// The seed (the same seed gives the same numbers).
    pub seed: u64,
    /// Samples per sensor that hit the range and were clipped.
    pub saturated: Vec<u64>,
    note: String,
}

#[pymethods]
impl Simulation {
    /// Writes the simulation as a mimu array CSV (`t,imu0.gx,...`, deg/s), the file
    /// `mimu simulate -o PATH.csv` writes, with `decimals` decimals (6 = 1e-6 deg/s).
    #[pyo3(signature = (path, decimals=6))]
    fn to_csv(&self, py: Python<'_>, path: PathBuf, decimals: usize) -> PyResult<()> {
        let t = self.t_s.bind(py).readonly();
        let g = self.gyro.bind(py).readonly();
        let tr = self.truth.bind(py).readonly();
        let n_imus = self.imu_names.len();
        let block = Block {
            n_imus,
            first_index: 0,
            t_s: t.as_array().to_vec(),
            truth_dps: tr
                .as_array()
                .rows()
                .into_iter()
                .map(|r| [r[0], r[1], r[2]])
                .collect(),
            gyro_dps: g
                .as_array()
                .as_standard_layout()
                .as_slice()
                .unwrap_or(&[])
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        };
        let note = self.note.clone();
        py.detach(move || -> Result<(), Error> {
            let io = |e: std::io::Error| {
                Error::from(mimu_sim::SimError::Io {
                    path: path.clone(),
                    source: e,
                })
            };
            let file = std::fs::File::create(&path).map_err(io)?;
            let mut w = ArrayCsvWriter::new(file, n_imus, &[&note], decimals).map_err(io)?;
            w.write_block(&block).map_err(io)?;
            w.finish().map_err(io)?;
            Ok(())
        })?;
        Ok(())
    }

    fn __len__(&self) -> usize {
        self.frames
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({} frames of {} IMUs at {} Hz, seed {})",
            self.frames,
            self.imu_names.len(),
            self.rate_hz,
            self.seed
        )
    }
}

/// Simulates an array of MEMS gyros (seeded: the same arguments give the same numbers).
///
/// Parameters
/// ----------
/// duration : float
///     Seconds to simulate.
/// preset : str
///     A built-in array: 'paper' (four MPU9150s, the paper's Table 1 ARW and RRW, 200 Hz,
///     +-2000 deg/s, quantized at 1/16.4 deg/s). Ignored when ``config`` is given.
/// rate : float, optional
///     Sample rate, Hz (overrides the configuration's).
/// seed : int
///     Seed of the random numbers (default 0).
/// profile : str
///     Motion: 'static', 'rate:DPS[:AXIS]', 'sine:HZ:AMP[:AXIS]', 'seq:SPEC@S,SPEC@S,...' or
///     'truth:PATH' (default 'static').
/// config : str or os.PathLike, optional
///     An array configuration in TOML (see ``mimu simulate --preset paper --dump-config``).
///
/// Returns
/// -------
/// Simulation
///     ``t_s``, ``t_ns``, ``gyro`` [frames, imus, 3] (deg/s), ``truth`` [frames, 3], ...;
///     ``to_csv(path)`` writes the mimu array CSV.
///
/// Raises
/// ------
/// ValueError
///     A bad duration, rate, preset, profile or configuration.
/// OSError
///     A configuration or truth file that cannot be read.
#[pyfunction]
#[pyo3(signature = (duration, preset="paper", rate=None, seed=0, profile="static", config=None))]
pub fn simulate(
    py: Python<'_>,
    duration: f64,
    preset: &str,
    rate: Option<f64>,
    seed: u64,
    profile: &str,
    config: Option<PathBuf>,
) -> PyResult<Simulation> {
    let origin = match &config {
        Some(p) => format!("config={}", p.display()),
        None => format!("preset={preset}"),
    };
    let profile_text = profile.to_string();
    let preset = preset.to_string();
    let run = py.detach(move || -> Result<_, Error> {
        let mut cfg = match &config {
            Some(path) => ArrayConfig::from_toml_file(path)?,
            None => ArrayConfig::preset(&preset)?,
        };
        if let Some(r) = rate {
            cfg.rate_hz = r;
            cfg.validate()?;
        }
        let spec: ProfileSpec = profile_text.parse()?;
        let mut sim = ArraySimulator::new(&cfg, &spec, duration, seed)?;
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        let n = sim.imu_count();
        let frames = sim.frame_count() as usize;
        let mut t = Vec::with_capacity(frames);
        let mut truth = Vec::with_capacity(frames * 3);
        let mut gyro = Vec::with_capacity(frames * n * 3);
        let mut block = Block::default();
        while sim.fill_block(&mut block, 8192, threads)? > 0 {
            t.extend(&block.t_s);
            truth.extend(block.truth_dps.iter().flatten());
            gyro.extend(block.gyro_dps.iter().flatten());
        }
        let saturated = (0..n).map(|i| sim.saturated_samples(i)).collect::<Vec<_>>();
        Ok((cfg.rate_hz, n, t, truth, gyro, saturated))
    })?;
    let (rate_hz, n, t, truth, gyro, saturated) = run;
    let frames = t.len();
    let shape_err = |e: numpy::ndarray::ShapeError| Error::value(format!("shape: {e}"));
    let t_ns: Vec<i64> = (0..frames)
        .map(|k| (k as f64 * 1e9 / rate_hz).round() as i64)
        .collect();
    let gyro = Array3::from_shape_vec((frames, n, 3), gyro).map_err(shape_err)?;
    let truth = Array2::from_shape_vec((frames, 3), truth).map_err(shape_err)?;
    let note = format!(
        "mimu simulate {origin} profile={profile} duration_s={duration} rate_hz={rate_hz} seed={seed}"
    );
    Ok(Simulation {
        frames,
        t_s: PyArray1::from_vec(py, t).unbind(),
        t_ns: PyArray1::from_vec(py, t_ns).unbind(),
        gyro: gyro.into_pyarray(py).unbind(),
        truth: truth.into_pyarray(py).unbind(),
        imu_names: (0..n).map(|i| format!("imu{i}")).collect(),
        gyro_unit: "deg/s".to_string(),
        rate_hz,
        seed,
        saturated,
        note,
    })
}

/// Adds `simulate` and `Simulation` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_class::<Simulation>()?;
    Ok(())
}
