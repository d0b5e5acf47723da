//! `mimu reproduce`: re-runs the paper's experiments (Tables 1-5, Figs 2, 5-8) on the simulated
//! paper array and writes `report.md`, `results.json` and the figures (SVG) into one folder,
//! over `mimu::reproduce::run` (same seed, same bytes).
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;

use mimu::reproduce::experiments::Plan;
use mimu::reproduce::run::STEPS;

use crate::cli::whole;
use crate::messages::message;

/// Arguments of `mimu reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder (created if missing; `--out` is its former name).
    #[arg(
        short = 'o',
        long = "output",
        visible_alias = "out",
        default_value = "mimu-reproduce"
    )]
    pub out: PathBuf,
    /// Seed of the simulation.
    #[arg(long, default_value_t = 1, value_parser = whole(0u64.., ""))]
    pub seed: u64,
    /// Short runs (under a minute on two cores) instead of the paper's durations.
    #[arg(long)]
    pub quick: bool,
    /// Simulator threads (the results do not depend on it); default: all cores.
    #[arg(long, value_parser = whole(0usize.., ""))]
    pub threads: Option<usize>,
}

struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    fn new(steps: u64) -> Progress {
        if !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let pb = indicatif::ProgressBar::new(steps);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{elapsed_precise} {bar:30} {pos}/{len} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Progress(Some(pb))
    }

    fn step(&self, msg: &str) {
        match &self.0 {
            Some(pb) => {
                pb.inc(1);
                pb.set_message(msg.to_string());
            }
            None => message!("mimu reproduce: {msg}"),
        }
    }
}

/// Runs `mimu reproduce`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let plan = Plan::new(args.seed, args.quick, threads);
    let progress = Progress::new(STEPS);
    let checks = mimu::reproduce::run::run(&plan, &args.out, |m| progress.step(m))?;
    let out = &args.out;
    if let Some(pb) = &progress.0 {
        pb.finish_and_clear();
    }
    let failed = checks.iter().filter(|c| !c.1).count();
    message!("report: {}", out.join("report.md").display());
    message!(
        "results: {} (figures beside it)",
        out.join("results.json").display()
    );
    if failed > 0 {
        message!("error: {failed} acceptance check(s) failed, see the report");
        return Ok(ExitCode::from(1));
    }
    message!("all {} acceptance checks passed", checks.len());
    Ok(ExitCode::SUCCESS)
}
