//! `mimu calibrate`: per IMU and axis, the bias (mean of the static log, `mimu_core::calib`) and
//! the noise terms through the Allan analysis (`mimu-allan`): ARW read at tau = 1 s (eq 25) and
//! RRW at tau = 3 s (eq 26) of the overlapping Allan deviation. A static stretch shorter than
//! 2 s gives the ARW from the sample std instead (ARW = sigma / sqrt(fs)), said so in the file.
//! Rotations come from a Kalibr chain (`T_i_b`) or default to identity.
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_allan::{Deviation, Options, Phase, analyze, deviation_at, fit};
use mimu_core::calib::{SensorBiasEstimator, arw_from_sample_std};
use mimu_io::kalibr::KalibrChain;
use mimu_io::kalibr_match::Matching;
use mimu_io::{Calibration, Frame, ImuCalibration};

use super::log_input::{LogArgs, in_window, progress, report_stats, sections};
use super::paths::{Named, check_outputs, some};

/// Arguments of `mimu calibrate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub log: LogArgs,
    /// Output calibration file (TOML).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Kalibr multi-IMU chain (yaml) whose T_i_b give the rotations sensor -> body. Each log
    /// IMU is matched to a chain IMU by topic (an MCAP topic = the chain's rostopic) or by file
    /// name (`run1_imu1.csv` is chain imu1), never by position: a log that names its IMUs only
    /// by position (an array CSV's imu0, imu1, ...) needs --kalibr-map, and so does an unknown
    /// or ambiguous name.
    #[arg(long)]
    pub kalibr_chain: Option<PathBuf>,
    /// Chain names of the log's IMUs in order (e.g. imu1,imu2).
    #[arg(
        long,
        value_delimiter = ',',
        requires = "kalibr_chain",
        conflicts_with = "kalibr_map"
    )]
    pub kalibr_imus: Vec<String>,
    /// Which chain IMU each log IMU is: LOG=CHAIN pairs, comma separated, e.g.
    /// `imu0=imu1,imu1=imu2` (a log IMU by its name, file stem or position imuI).
    #[arg(long, value_delimiter = ',', value_parser = parse_pair, requires = "kalibr_chain")]
    pub kalibr_map: Vec<(String, String)>,
    /// Use only the log from this time on, s after its first sample.
    #[arg(long)]
    pub from_s: Option<f64>,
    /// Use only the log before this time, s after its first sample.
    #[arg(long)]
    pub to_s: Option<f64>,
    /// Static sections as JSON `{"name": {"start": i, "end": j}}` (sample indices, imucal style).
    #[arg(long)]
    pub sections: Option<PathBuf>,
    /// Which sections are static (comma separated); default all of --sections.
    #[arg(long = "static", value_delimiter = ',')]
    pub static_sections: Vec<String>,
    /// Take the ARW from the Kalibr chain's `gyroscope_noise_density` (and the RRW from its
    /// `gyroscope_random_walk`) instead of the static log; the bias still comes from the log.
    #[arg(long, requires = "kalibr_chain")]
    pub kalibr_noise: bool,
}

fn parse_pair(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((a, b)) if !a.trim().is_empty() && !b.trim().is_empty() => {
            Ok((a.trim().to_string(), b.trim().to_string()))
        }
        _ => Err(format!("`{s}` is not LOG_IMU=CHAIN_IMU")),
    }
}

/// Overlapping Allan terms (summed over segments) needed at tau = 1 s before its ARW is used:
/// 10 averaging lengths, about 10 independent estimates.
const MIN_ALLAN_TERMS_PER_M: u64 = 10;

/// Per-IMU-axis accumulation of one static segment.
struct Segment {
    rates: Vec<Vec<[f64; 3]>>,
}

/// Runs `mimu calibrate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut inputs = args.log.named();
    inputs.extend(some("--kalibr-chain", &args.kalibr_chain));
    inputs.extend(some("--sections", &args.sections));
    check_outputs(&inputs, &[Named::new("-o", &args.output)])?;
    let mut reader = args.log.open()?;
    let meta = reader.meta().clone();
    let n = meta.imu_count;
    let ranges = match &args.sections {
        Some(path) => Some(sections(path, &args.static_sections)?),
        None => {
            if !args.static_sections.is_empty() {
                bail!("--static needs --sections");
            }
            None
        }
    };
    let mut bias: Vec<SensorBiasEstimator<f64>> =
        (0..n).map(|_| SensorBiasEstimator::new()).collect();
    let mut segments: Vec<Segment> = Vec::new();
    let mut current: Option<usize> = None;
    let bar = progress(reader.as_ref(), "calibrate");
    let mut frame = Frame::for_meta(&meta);
    let mut index: u64 = 0;
    let mut t_first = None;
    let mut t_last = 0.0;
    let mut invalid = 0u64;
    while reader.next_frame(&mut frame)? {
        let t0 = *t_first.get_or_insert(frame.t_s());
        let rel = frame.t_s() - t0;
        let segment_id = match &ranges {
            Some(r) => r.iter().position(|(_, s, e)| index >= *s && index < *e),
            None => in_window(rel, args.from_s, args.to_s).then_some(0),
        };
        index += 1;
        let past_end = match &ranges {
            Some(r) => r.iter().all(|(_, _, e)| index > *e),
            None => args.to_s.is_some_and(|t| rel >= t),
        };
        if past_end {
            break;
        }
        if index.is_multiple_of(65_536) {
            bar.set_position(reader.bytes_read());
        }
        let Some(seg) = segment_id else {
            current = None;
            continue;
        };
        if frame.valid.iter().any(|v| !v) {
            // A grid point without every IMU breaks the Allan analysis' uniform sampling.
            invalid += 1;
            current = None;
            continue;
        }
        if current != Some(seg) || segments.is_empty() {
            segments.push(Segment {
                rates: vec![Vec::new(); n],
            });
            current = Some(seg);
        }
        let s = segments.last_mut().context("segment")?;
        for i in 0..n {
            bias[i].push(frame.gyro[i]);
            s.rates[i].push(frame.gyro[i]);
        }
        t_last = rel;
    }
    bar.finish_and_clear();
    report_stats(&reader.stats());
    let samples = bias
        .first()
        .map(|b| b.axis(0).map(|a| a.count).unwrap_or(0))
        .unwrap_or(0);
    if samples < 2 {
        bail!(
            "{}: fewer than 2 static samples selected (check --from-s/--to-s or --sections)",
            args.log.display()
        );
    }
    let rate_hz = meta
        .nominal_rate_hz
        .unwrap_or_else(|| (index.saturating_sub(1)) as f64 / t_last.max(f64::MIN_POSITIVE));
    let unit = meta.gyro_unit;
    let tau0 = 1.0 / rate_hz;
    let m1 = rate_hz.round() as u64;
    let m3 = (3.0 * rate_hz).round() as u64;
    // Allan deviation at tau = 1 s and 3 s per segment long enough, averaged over the segments
    // (variances weighted by their number of terms).
    let terms = |m: u64| -> u64 {
        segments
            .iter()
            .map(|s| (s.rates[0].len() as u64).saturating_sub(2 * m))
            .sum()
    };
    let allan_ok = terms(m1) >= MIN_ALLAN_TERMS_PER_M * m1;
    let rrw_ok = terms(m3) >= MIN_ALLAN_TERMS_PER_M * m3;
    // RRW (eq 26) is the +1/2 slope line read at tau = 3 s, not sigma(3 s) itself: on a
    // white-noise dominated curve sigma(3 s) = ARW / sqrt(3), which says nothing of the bias
    // walk. So read it with mimu-allan's slope lines on the whole OADEV curve of the longest
    // static segment; the term is left out (and the reason written) where no +1/2 slope shows.
    let longest = segments.iter().max_by_key(|s| s.rates[0].len());
    let units = fit::TermUnits::for_rate_unit(&unit.to_string());
    let mut rrw_missing: Vec<String> = Vec::new();
    let mut imus = Vec::with_capacity(n);
    for i in 0..n {
        let mut b = [0.0; 3];
        let mut std = [0.0; 3];
        let mut arw = [0.0; 3];
        let mut rrw = [0.0; 3];
        for a in 0..3 {
            let axis = bias[i].axis(a).context("axis")?;
            b[a] = axis.bias_dps;
            std[a] = axis.std_dps;
            let mut var1 = (0.0, 0u64);
            let mut var3 = (0.0, 0u64);
            for s in &segments {
                let y: Vec<f64> = s.rates[i].iter().map(|r| r[a]).collect();
                if (y.len() as u64) <= 2 * m1 {
                    continue;
                }
                let phase = Phase::from_rate(y, rate_hz).map_err(|e| anyhow::anyhow!("{e}"))?;
                let (d1, n1) = deviation_at(phase.samples(), tau0, Deviation::Oadev, m1);
                if n1 > 0 {
                    var1.0 += d1 * d1 * n1 as f64;
                    var1.1 += n1;
                }
                let (d3, n3) = deviation_at(phase.samples(), tau0, Deviation::Oadev, m3);
                if n3 > 0 {
                    var3.0 += d3 * d3 * n3 as f64;
                    var3.1 += n3;
                }
            }
            arw[a] = if allan_ok && var1.1 > 0 {
                // sigma(tau = 1 s) = N (eq 25), in unit * sqrt(s).
                (var1.0 / var1.1 as f64).sqrt()
            } else {
                arw_from_sample_std(axis.std_dps, rate_hz)
            };
            rrw[a] = f64::NAN;
            if let (true, Some(seg)) = (rrw_ok && var3.1 > 0, longest) {
                let y: Vec<f64> = seg.rates[i].iter().map(|r| r[a]).collect();
                let phase = Phase::from_rate(y, rate_hz).map_err(|e| anyhow::anyhow!("{e}"))?;
                let analysis = analyze(&phase, &Options::default())
                    .map_err(|e| anyhow::anyhow!("imu{i} axis {a}: Allan analysis: {e}"))?;
                if let Some(curve) = analysis.curve(Deviation::Oadev) {
                    let term = fit::slope_lines(&curve.points, &units).rrw;
                    match term.value {
                        // the +1/2 line's value at tau = 3 s = K, in unit / sqrt(s)
                        Some(k) => rrw[a] = k,
                        None => rrw_missing.push(format!(
                            "imu{i} axis {a}: {}",
                            term.reason.unwrap_or_else(|| "no +1/2 slope".into())
                        )),
                    }
                }
            }
            if arw[a].is_nan() || arw[a] <= 0.0 {
                bail!(
                    "imu{i} axis {a}: the static data are constant, so their noise (ARW) is 0 and \
                     cannot weight the fusion; use a longer or noisier static log"
                );
            }
        }
        imus.push(ImuCalibration {
            index: i,
            bias: b,
            arw,
            rotation: None,
            rrw: rrw_ok
                .then_some(rrw)
                .filter(|r| r.iter().all(|v| v.is_finite())),
            std: Some(std),
            samples: Some(samples),
            name: meta.imu_names.get(i).cloned(),
        });
    }
    if let Some(chain_path) = &args.kalibr_chain {
        let chain = KalibrChain::read(chain_path)?;
        let how = if !args.kalibr_imus.is_empty() {
            Matching::Names(&args.kalibr_imus)
        } else if !args.kalibr_map.is_empty() {
            Matching::Map(&args.kalibr_map)
        } else {
            Matching::Auto
        };
        let matched = chain
            .match_imus(&meta.imu_names, how)
            .map_err(|e| anyhow::anyhow!("{}: {e}", chain_path.display()))?;
        let to_unit = mimu_io::GyroUnit::RadPerS.factor_to(unit);
        for (c, k) in imus.iter_mut().zip(matched) {
            c.rotation = Some(k.rotation_sensor_to_body());
            if args.kalibr_noise {
                let arw = k.gyroscope_noise_density.with_context(|| {
                    format!(
                        "{}: {} has no gyroscope_noise_density",
                        chain_path.display(),
                        k.name
                    )
                })?;
                // rad/s/sqrt(Hz) = rad/sqrt(s): the same number as an ARW in rad/s*sqrt(s).
                c.arw = [arw * to_unit; 3];
                c.rrw = k.gyroscope_random_walk.map(|r| [r * to_unit; 3]);
            }
            c.name = Some(format!(
                "{} (Kalibr {})",
                c.name.clone().unwrap_or_default(),
                k.name
            ));
        }
    }
    let arw_method = if args.kalibr_noise {
        "Kalibr gyroscope_noise_density (rad/s/sqrt(Hz)) as the ARW, gyroscope_random_walk as the RRW".to_string()
    } else if allan_ok {
        format!(
            "overlapping Allan deviation (mimu-allan) at tau = 1 s (eq 25); rrw at tau = 3 s (eq 26){}",
            if !rrw_ok {
                " not available: static data shorter than about 36 s".to_string()
            } else if !rrw_missing.is_empty() {
                format!(
                    " (the +1/2 slope line of the OADEV curve); left out, the data cannot support it: {}",
                    rrw_missing.join("; ")
                )
            } else {
                " (the +1/2 slope line of the OADEV curve of the longest static segment)"
                    .to_string()
            }
        )
    } else {
        "sample std / sqrt(rate_hz) (white noise assumed): the static data (about 12 s needed) are too short for the Allan deviation at tau = 1 s".to_string()
    };
    let calibration = Calibration {
        rate_hz,
        gyro_unit: unit,
        arw_method: Some(arw_method),
        source: Some(format!(
            "{} ({} static samples in {} segment(s){})",
            args.log.display(),
            samples,
            segments.len(),
            if invalid > 0 {
                format!(", {invalid} grid points without every IMU left out")
            } else {
                String::new()
            }
        )),
        imu: imus,
    };
    calibration.write(&args.output)?;
    let angle = unit.angle_unit();
    eprintln!(
        "calibrated {n} IMUs from {samples} static samples at {rate_hz:.3} Hz ({:.3} s) -> {}",
        samples as f64 / rate_hz,
        args.output.display()
    );
    for c in &calibration.imu {
        eprintln!(
            "  imu{}: bias [{:.6}, {:.6}, {:.6}] {unit}, arw [{:.3e}, {:.3e}, {:.3e}] {angle}/sqrt(s)",
            c.index, c.bias[0], c.bias[1], c.bias[2], c.arw[0], c.arw[1], c.arw[2]
        );
    }
    Ok(ExitCode::SUCCESS)
}
