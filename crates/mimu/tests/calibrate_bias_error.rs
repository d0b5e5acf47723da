//! The standard error of the bias that `mimu::calibrate` writes (`bias_std_error`), against
//! known truth: white noise, where it must be the textbook `sigma / sqrt(n)`, also over several
//! static segments; and white noise plus a rate random walk, where `sigma / sqrt(n)` is far too
//! optimistic and the truth is the Allan deviation at tau = the record length (how far the mean
//! of the next stretch as long differs), checked against that scatter itself.
//! `cargo test --release -p mimu --test calibrate_bias_error -- --nocapture` prints the figures.
use mimu::calibrate::{CalibrateOptions, Section, Selection, calibrate};
use mimu_core::rng::NormalStream;
use mimu_io::{Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};

const RATE_HZ: f64 = 200.0;

/// One IMU's samples in memory, at exactly `RATE_HZ`.
struct Memory {
    meta: LogMeta,
    rates: Vec<[f64; 3]>,
    next: usize,
}

impl Memory {
    fn new(rates: Vec<[f64; 3]>) -> Memory {
        Memory {
            meta: LogMeta {
                format: Format::ArrayCsv,
                imu_count: 1,
                gyro_unit: GyroUnit::DegPerS,
                accel_unit: None,
                nominal_rate_hz: Some(RATE_HZ),
                imu_names: vec!["imu0".into()],
                time_note: None,
                interpolated: false,
                notes: Vec::new(),
            },
            rates,
            next: 0,
        }
    }
}

impl FrameReader for Memory {
    fn meta(&self) -> &LogMeta {
        &self.meta
    }
    fn next_frame(&mut self, frame: &mut Frame) -> mimu_io::Result<bool> {
        let Some(r) = self.rates.get(self.next) else {
            return Ok(false);
        };
        frame.t_ns = (self.next as f64 * 1e9 / RATE_HZ).round() as i64;
        frame.gyro[0] = *r;
        frame.valid[0] = true;
        self.next += 1;
        Ok(true)
    }
    fn stats(&self) -> ReadStats {
        ReadStats::default()
    }
}

/// `n` samples per axis of white noise of std `sigma` (deg/s) plus a rate random walk of
/// density `rrw` (deg/s/sqrt(s)), seeded.
fn noise(seed: u64, n: usize, sigma: f64, rrw: f64) -> Vec<[f64; 3]> {
    let mut white: [NormalStream; 3] = std::array::from_fn(|a| NormalStream::new(seed, a as u64));
    let mut walk: [NormalStream; 3] =
        std::array::from_fn(|a| NormalStream::new(seed, 3 + a as u64));
    let step = rrw / RATE_HZ.sqrt();
    let mut bias = [0.0; 3];
    (0..n)
        .map(|_| {
            std::array::from_fn(|a| {
                bias[a] += step * walk[a].next_normal();
                bias[a] + sigma * white[a].next_normal()
            })
        })
        .collect()
}

fn run(rates: Vec<[f64; 3]>, selection: Selection) -> mimu_io::ImuCalibration {
    let options = CalibrateOptions {
        selection,
        kalibr: None,
        source: "memory".into(),
        allow_motion: false,
    };
    let mut reader = Memory::new(rates);
    let out = calibrate(&mut reader, &options, &mut |_| {}).unwrap();
    out.calibration.imu.into_iter().next().unwrap()
}

#[test]
fn white_noise_gives_sigma_over_sqrt_n() {
    let (sigma, n, seeds) = (0.1, 24_000usize, 20u64);
    let truth = sigma / (n as f64).sqrt();
    let mut ratios = Vec::new();
    for seed in 0..seeds {
        let imu = run(noise(seed, n, sigma, 0.0), Selection::All);
        ratios.extend(imu.bias_std_error.unwrap().map(|se| se / truth));
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    let (lo, hi) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(*r), h.max(*r)));
    eprintln!(
        "FIGURES white noise, {seeds} seeds x 3 axes of {n} samples: bias_std_error / (sigma/sqrt(n)) mean {mean:.4}, range {lo:.4}..{hi:.4}"
    );
    // never below the white-noise value, which is the truth to about 1 %; above it where the
    // longest taus of a 120 s record happen to lie high (they cannot rule out correlated noise)
    assert!(lo > 0.98 && hi < 2.5, "{lo}..{hi}");
    assert!(mean < 1.25, "{mean}");
}

#[test]
fn white_noise_over_several_segments_pools_to_sigma_over_sqrt_n() {
    let sigma = 0.1;
    let rates = noise(7, 30_000, sigma, 0.0);
    let sections = [(0, 4_000), (6_000, 14_000), (16_000, 28_000)];
    let n: u64 = sections.iter().map(|(a, b)| b - a).sum();
    let selection = Selection::Sections(
        sections
            .iter()
            .enumerate()
            .map(|(k, &(start, end))| Section {
                name: format!("s{k}"),
                start,
                end,
            })
            .collect(),
    );
    let imu = run(rates, selection);
    assert_eq!(imu.samples, Some(n));
    let truth = sigma / (n as f64).sqrt();
    let ratios = imu.bias_std_error.unwrap().map(|se| se / truth);
    eprintln!("FIGURES white noise in 3 segments ({n} samples): ratios {ratios:?}");
    for r in ratios {
        assert!(r > 0.95 && r < 1.5, "{ratios:?}");
    }
}

#[test]
fn a_rate_random_walk_is_seen_where_sigma_over_sqrt_n_is_not() {
    // N = 0.01 deg/sqrt(s) (sigma = N sqrt(fs)), K = 3e-3 deg/s/sqrt(s), T = 60 s:
    // sigma_A^2(T) = N^2 / T + K^2 T / 3, a hundred times sigma^2 / n
    let (arw, rrw, t_s, seeds) = (0.01, 3e-3, 60.0, 24u64);
    let sigma = arw * RATE_HZ.sqrt();
    let n = (t_s * RATE_HZ) as usize;
    let truth = (arw * arw / t_s + rrw * rrw * t_s / 3.0).sqrt();
    let (mut estimates, mut naive, mut next_minus_this) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 0..seeds {
        let rates = noise(100 + seed, 2 * n, sigma, rrw);
        let mean = |r: &[[f64; 3]], a: usize| r.iter().map(|x| x[a]).sum::<f64>() / n as f64;
        for a in 0..3 {
            next_minus_this.push((mean(&rates[n..], a) - mean(&rates[..n], a)).powi(2) / 2.0);
        }
        let imu = run(rates[..n].to_vec(), Selection::All);
        let std = imu.std.unwrap();
        for a in 0..3 {
            estimates.push(imu.bias_std_error.unwrap()[a].powi(2));
            naive.push((std[a] / (n as f64).sqrt()).powi(2));
        }
    }
    let rms = |v: &[f64]| (v.iter().sum::<f64>() / v.len() as f64).sqrt() / truth;
    let (scatter, estimate, naive) = (rms(&next_minus_this), rms(&estimates), rms(&naive));
    eprintln!(
        "FIGURES white + rate random walk, {seeds} seeds x 3 axes of {t_s} s, rms / ADEV(T): \
         bias_std_error {estimate:.3}, std/sqrt(n) {naive:.3}; the truth as seen, \
         sqrt(mean (next - this)^2 / 2), {scatter:.3}"
    );
    // the truth itself: the scatter of the next stretch's mean (72 samples: +-17 % at 2 sigma)
    assert!((scatter - 1.0).abs() < 0.25, "{scatter}");
    // a 60 s record shows its noise up to 30 s: low, but many times nearer than std/sqrt(n)
    assert!(naive < 0.1, "{naive}");
    assert!(estimate > 0.4 && estimate < 1.3, "{estimate}");
}
