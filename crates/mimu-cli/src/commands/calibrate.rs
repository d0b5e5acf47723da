//! `mimu calibrate`: the arguments and the report of [`mimu::calibrate`] (bias and noise terms
//! per IMU and axis from a static log, rotations from a Kalibr chain).
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::bail;
use mimu::calibrate::{CalibrateOptions, KalibrOptions, Selection, calibrate};
use mimu::static_detect::{StaticOptions, describe_s};
use mimu_io::kalibr::KalibrChain;
use mimu_io::kalibr_match::Matching;

use super::log_input::{LogArgs, check_window, progress, report_stats, sections};
use super::paths::{Named, check_outputs, some};
use crate::messages::message;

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
    /// Which sections are static (comma separated); default all of --sections (`--static` is
    /// its former name).
    #[arg(
        long = "static-sections",
        visible_alias = "static",
        value_delimiter = ','
    )]
    pub static_sections: Vec<String>,
    /// Use the whole log (or the --from-s/--to-s window) as it is, without looking for the
    /// stretches at rest (the default finds them: `mimu::static_detect`). Like
    /// --from-s/--to-s/--sections, it is still tested and refused where it moves.
    #[arg(long)]
    pub whole_log: bool,
    /// Use the data given as static (--from-s/--to-s, --sections, --whole-log) even where the
    /// moving-variance test finds motion in them.
    #[arg(long)]
    pub allow_motion: bool,
    /// Without --from-s/--to-s/--sections: the shortest stretch at rest that is used, s.
    #[arg(long, default_value_t = 2.0)]
    pub min_static_s: f64,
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

/// Runs `mimu calibrate`: the procedure is [`mimu::calibrate::calibrate`].
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut inputs = args.log.named();
    inputs.extend(some("--kalibr-chain", &args.kalibr_chain));
    inputs.extend(some("--sections", &args.sections));
    check_outputs(&inputs, &[Named::new("-o", &args.output)])?;
    check_window(args.from_s, args.to_s)?;
    let selection = match &args.sections {
        Some(path) => Selection::Sections(sections(path, &args.static_sections)?),
        None if !args.static_sections.is_empty() => bail!("--static-sections needs --sections"),
        None if args.from_s.is_none() && args.to_s.is_none() && args.whole_log => Selection::All,
        None if args.from_s.is_none() && args.to_s.is_none() => {
            if !(args.min_static_s.is_finite() && args.min_static_s > 0.0) {
                bail!("--min-static-s {} must be positive", args.min_static_s);
            }
            Selection::Detect(StaticOptions {
                min_segment_s: args.min_static_s,
                ..StaticOptions::default()
            })
        }
        None => Selection::Window {
            from_s: args.from_s,
            to_s: args.to_s,
        },
    };
    let chain = match &args.kalibr_chain {
        Some(path) => Some((KalibrChain::read(path)?, path.display().to_string())),
        None => None,
    };
    let kalibr = chain.as_ref().map(|(chain, name)| KalibrOptions {
        chain,
        chain_name: name.clone(),
        matching: if !args.kalibr_imus.is_empty() {
            Matching::Names(&args.kalibr_imus)
        } else if !args.kalibr_map.is_empty() {
            Matching::Map(&args.kalibr_map)
        } else {
            Matching::Auto
        },
        noise_from_chain: args.kalibr_noise,
    });
    let options = CalibrateOptions {
        selection,
        kalibr,
        source: args.log.display(),
        allow_motion: args.allow_motion,
    };
    let mut reader = args.log.open()?;
    let bar = progress(reader.as_ref(), "calibrate");
    let out = calibrate(reader.as_mut(), &options, &mut |b| bar.set_position(b));
    bar.finish_and_clear();
    report_stats(&reader.stats());
    let out = out?;
    let c = &out.calibration;
    c.write(&args.output)?;
    let (unit, angle) = (c.gyro_unit, c.gyro_unit.angle_unit());
    message!(
        "calibrated {} IMUs from {} static samples at {:.3} Hz ({:.3} s) -> {}",
        c.imu.len(),
        out.samples,
        c.rate_hz,
        out.samples as f64 / c.rate_hz,
        args.output.display()
    );
    if let Some(d) = &out.detected {
        message!(
            "  at rest (moving-variance test; --from-s/--to-s or --sections to choose): {}",
            describe_s(d)
        );
    }
    for i in &c.imu {
        let se = i.bias_std_error.unwrap_or([f64::NAN; 3]);
        message!(
            "  imu{}: bias [{:.6} +- {:.1e}, {:.6} +- {:.1e}, {:.6} +- {:.1e}] {unit}, arw [{:.3e}, {:.3e}, {:.3e}] {angle}/sqrt(s)",
            i.index,
            i.bias[0],
            se[0],
            i.bias[1],
            se[1],
            i.bias[2],
            se[2],
            i.arw[0],
            i.arw[1],
            i.arw[2]
        );
        if i.vrw.is_some() || i.position.is_some() {
            let v3 = |v: Option<[f64; 3]>, p: usize| {
                v.map_or("-".to_string(), |v| {
                    format!("[{:.p$}, {:.p$}, {:.p$}]", v[0], v[1], v[2])
                })
            };
            message!(
                "        accelerometers: vrw {} m/s/sqrt(s), position {} m (body frame)",
                v3(i.vrw, 6),
                v3(i.position, 4)
            );
        }
        if let Some(n) = &i.noise {
            let terms: Vec<String> = n
                .terms()
                .iter()
                .map(|(name, t)| {
                    let v = t
                        .values()
                        .map(|v| v.map_or("-".to_string(), |v| format!("{v:.3e}")));
                    format!("{name} [{}] {}", v.join(", "), t.unit)
                })
                .collect();
            message!(
                "        {} ({:.1} % intervals in the file; - = not supported by the data): {}",
                n.method,
                100.0 * n.confidence,
                terms.join(", ")
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
