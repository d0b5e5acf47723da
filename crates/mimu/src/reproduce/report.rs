//! `report.md`: every table with the simulation, the theory and the paper side by side, and a
//! sentence on where they agree or differ and why. Sentences are built from the numbers.
use std::fmt::Write as _;

use super::experiments::{
    AXES, CorrelationRow, Digitisation, Fig5Row, N_IMUS, PAPER_HORIZON, Plan, StaticRun, Table1,
    TurntableRow,
};
use super::paper;

fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".into(), |x| format!("{x:.digits$}"))
}

fn sci(v: Option<f64>) -> String {
    v.map_or_else(|| "n/a".into(), |x| format!("{x:.3e}"))
}

/// The whole report.
pub struct Inputs<'a> {
    /// Durations and seed.
    pub plan: &'a Plan,
    /// Table 1.
    pub table1: &'a Table1,
    /// Tables 4-5.
    pub static_run: &'a StaticRun,
    /// Tables 2-3.
    pub turntable: &'a [TurntableRow],
    /// Fig 5.
    pub fig5: &'a [Fig5Row],
    /// The correlated-sensor runs.
    pub correlation: &'a [CorrelationRow],
    /// Saturation and quantization.
    pub digitisation: &'a Digitisation,
    /// Acceptance checks: (description, passed).
    pub checks: &'a [(String, bool)],
}

/// Renders `report.md`.
pub fn render(r: &Inputs<'_>) -> String {
    let mut s = String::new();
    let p = r.plan;
    let _ = writeln!(
        s,
        "# mimu reproduce: the paper's experiments on the simulated paper array\n"
    );
    let _ = writeln!(
        s,
        "Seed {}, {} run. The array is `mimu simulate --preset paper`: four MPU9150 gyros at 200 Hz and \
         +-2000 deg/s (1/16.4 deg/s per LSB), with the per-sensor ARW and RRW of the paper's Table 1, \
         sampling skews of 0-0.12 ms, independent white noise and no bias instability. Every fusion is \
         the paper's two layers: bias removal, the MMSE fuser with R_i = ARW_i^2 from Table 1 (eqs 8-10), \
         then the iterative UFIR filter with K = 1 (eqs 18-21). Durations: Table 1 {:.1} h at {} Hz \
         (paper: 24 h), static {:.1} h (paper: 2 h), turntable {:.0} s per rate (paper: 5 min), sine {:.0} s.\n",
        p.seed,
        if p.quick {
            "a quick (`--quick`, shortened)"
        } else {
            "a full"
        },
        p.table1_duration_s / 3600.0,
        p.table1_rate_hz,
        p.static_duration_s / 3600.0,
        p.turntable_duration_s,
        p.sine_duration_s
    );
    let _ = writeln!(s, "## Acceptance checks\n");
    for (what, ok) in r.checks {
        let _ = writeln!(s, "- [{}] {what}", if *ok { "x" } else { " " });
    }
    s.push('\n');
    table1(&mut s, r.table1, p);
    table4(&mut s, r.static_run);
    table5(&mut s, r.static_run);
    tables23(&mut s, r.turntable);
    fig5(&mut s, r.fig5);
    correlation(&mut s, r.correlation, p);
    digitisation(&mut s, r.digitisation);
    let _ = writeln!(s, "## Figures\n");
    for (f, what) in [
        (
            "fig2_allan_sensor1.svg",
            "Fig 2: root Allan variance of sensor 1 with the slope lines of its ARW and RRW",
        ),
        (
            "fig5_sine.svg",
            "Fig 5: the sine through the filter for each horizon, with a zoom on a peak",
        ),
        (
            "fig6_turntable.svg",
            "Fig 6: turntable at 12, 24, 42 deg/s, each sensor and the fused rate",
        ),
        (
            "fig7_turntable.svg",
            "Fig 7: turntable at 60, 90, 150 deg/s",
        ),
        (
            "fig8_allan_static.svg",
            "Fig 8: root Allan variance of the static run, sensors and fused output",
        ),
    ] {
        let _ = writeln!(s, "- [{what}]({f})\n\n  ![{what}]({f})\n");
    }
    s
}

fn table1(s: &mut String, t: &Table1, p: &Plan) {
    let _ = writeln!(
        s,
        "## Table 1: ARW and RRW of each sensor from the long static run\n"
    );
    let _ = writeln!(
        s,
        "| sensor | injected ARW (deg/sqrt(s)) | expected with quantization | slope line (tau = 1 s) | 68 % interval | weighted fit | injected RRW (deg/s/sqrt(s)) | slope line (tau = 3 s) | weighted fit |\n|---|---|---|---|---|---|---|---|---|"
    );
    for row in &t.rows {
        let _ = writeln!(
            s,
            "| G{}{} | {:.4} | {:.5} | {} | {} - {} | {} | {:.3e} | {} | {} |",
            row.axis,
            row.sensor,
            row.injected_arw,
            row.expected_arw,
            opt(row.arw_slope, 5),
            opt(row.arw_slope_ci[0], 5),
            opt(row.arw_slope_ci[1], 5),
            opt(row.arw_fit, 5),
            row.injected_rrw,
            sci(row.rrw_slope),
            sci(row.rrw_fit)
        );
    }
    let arw_err: Vec<f64> = t
        .rows
        .iter()
        .filter_map(|r| r.arw_slope.map(|v| pct(v, r.expected_arw).abs()))
        .collect();
    let fit_err: Vec<f64> = t
        .rows
        .iter()
        .filter_map(|r| r.rrw_fit.map(|v| pct(v, r.injected_rrw).abs()))
        .collect();
    let slope_err: Vec<f64> = t
        .rows
        .iter()
        .filter_map(|r| r.rrw_slope.map(|v| pct(v, r.injected_rrw).abs()))
        .collect();
    let max = |v: &[f64]| v.iter().copied().fold(0.0f64, f64::max);
    let mean = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let smallest = t
        .rows
        .iter()
        .min_by(|a, b| a.injected_arw.total_cmp(&b.injected_arw));
    let _ = writeln!(
        s,
        "\nThe ARW comes back within {:.1} % (largest error) of the injected value once the quantization \
         noise is added (LSB^2/12 per sample, +{:.1} % for the smallest ARW): the paper's ARW column is \
         reproduced. The RRW is the weak term. With ARW about 0.01 deg/sqrt(s) and RRW of 1e-5 to \
         1.4e-4 deg/s/sqrt(s), the Allan minimum lies at 100-2000 s, so in {:.1} h the +1/2 slope shows \
         only in the last few, noisy taus. The paper's slope line read at tau = 3 s could be placed on \
         {} of 12 channels, with a mean error of {:.0} % (largest {:.0} %); the weighted fit supports \
         the term on {} of 12, with a mean error of {:.0} % (largest {:.0} %). So a {:.0} h log pins \
         the RRW to tens of percent at best, and four-digit RRW values like the paper's overstate \
         what such a log can tell.\n",
        max(&arw_err),
        smallest.map_or(0.0, |r| pct(r.expected_arw, r.injected_arw)),
        p.table1_duration_s / 3600.0,
        slope_err.len(),
        mean(&slope_err),
        max(&slope_err),
        fit_err.len(),
        mean(&fit_err),
        max(&fit_err),
        p.table1_duration_s / 3600.0
    );
}

fn table4(s: &mut String, st: &StaticRun) {
    let _ = writeln!(
        s,
        "## Table 4 and Fig 8: ARW of the static run, sensors and fused\n"
    );
    let _ = writeln!(
        s,
        "ARW here is sigma(tau = 1 s) of the overlapping Allan deviation (eq 25), in deg/sqrt(s). The \
         prediction is the inverse-variance combination of the sensors' ARW, (sum ARW_i^-2)^-1/2, times \
         {:.4}, the exact factor by which a 30-sample moving average lowers sigma(1 s) of white noise.\n",
        st.moving_average_allan_factor
    );
    let _ = writeln!(
        s,
        "| axis | sensor 1 | sensor 2 | sensor 3 | sensor 4 | fused (layer 1) | predicted (layer 1) | fused (both layers) | predicted | paper: sensors | paper: fused | improvement (sim) | improvement (paper) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for a in AXES {
        let t = &st.table4[a];
        let _ = writeln!(
            s,
            "| {a} | {:.5} | {:.5} | {:.5} | {:.5} | {:.5} | {:.5} | {:.5} | {:.5} | {} | {:.4} | {} | {} |",
            t.sensors[0],
            t.sensors[1],
            t.sensors[2],
            t.sensors[3],
            t.fused_layer1,
            t.predicted_layer1,
            t.fused,
            t.predicted_fused,
            t.paper_sensors.map(|v| format!("{v:.4}")).join(" / "),
            t.paper_fused,
            t.improvement.map(|v| format!("{v:.2}")).join(" / "),
            t.paper_improvement.map(|v| format!("{v:.2}")).join(" / ")
        );
    }
    let worst = AXES
        .iter()
        .map(|a| pct(st.table4[a].fused, st.table4[a].predicted_fused).abs())
        .fold(0.0, f64::max);
    let ratio_sim: f64 = AXES
        .iter()
        .map(|a| st.table4[a].sensors.iter().sum::<f64>() / N_IMUS as f64 / st.table4[a].fused)
        .sum::<f64>()
        / 3.0;
    let ratio_paper: f64 = (0..3)
        .map(|a| {
            paper::TABLE4_SENSOR_ARW[a].iter().sum::<f64>()
                / N_IMUS as f64
                / paper::TABLE4_FUSED_ARW[a]
        })
        .sum::<f64>()
        / 3.0;
    let level: f64 = AXES
        .iter()
        .map(|a| st.table4[a].sensors.iter().sum::<f64>())
        .sum::<f64>()
        / (0..3)
            .map(|a| paper::TABLE4_SENSOR_ARW[a].iter().sum::<f64>())
            .sum::<f64>();
    let _ = writeln!(
        s,
        "\nThe fused ARW matches the inverse-variance prediction within {worst:.1} % on every axis. The \
         improvement over the mean sensor is {ratio_sim:.2} here and {ratio_paper:.2} in the paper: both \
         are close to sqrt(4) = 2 divided by the moving-average factor, so the paper's gain is what \
         independent white noise predicts. The absolute values differ: the simulated sensors carry the \
         ARW of Table 1 (24 h run), which is {level:.2} times the sensors' ARW the paper reports in \
         Table 4 for the same sensors, so every simulated ARW is about twice the paper's; the paper does \
         not explain the difference between its two tables.\n"
    );
}

fn table5(s: &mut String, st: &StaticRun) {
    let _ = writeln!(s, "## Table 5: fused ARW of sensor subsets (deg/sqrt(s))\n");
    let _ = writeln!(
        s,
        "| sensors | x (sim) | x (predicted) | x (paper) | y (sim) | y (predicted) | y (paper) | z (sim) | z (predicted) | z (paper) |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for row in &st.table5 {
        let names: Vec<String> = row.sensors.iter().map(usize::to_string).collect();
        let _ = write!(s, "| {{{}}} ", names.join(","));
        for a in 0..3 {
            let _ = write!(
                s,
                "| {:.5} | {:.5} | {:.4} ",
                row.fused[a], row.predicted[a], row.paper[a]
            );
        }
        s.push_str("|\n");
    }
    let worst = st
        .table5
        .iter()
        .flat_map(|r| (0..3).map(move |a| pct(r.fused[a], r.predicted[a]).abs()))
        .fold(0.0, f64::max);
    let three: Vec<f64> = st
        .table5
        .iter()
        .filter(|r| r.sensors.len() == 3)
        .flat_map(|r| r.fused)
        .collect();
    let spread = if three.is_empty() {
        0.0
    } else {
        let (lo, hi) = three
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
        pct(hi, lo)
    };
    let two = st
        .table5
        .first()
        .map_or(f64::NAN, |r| r.fused.iter().sum::<f64>() / 3.0);
    let four = st
        .table5
        .last()
        .map_or(f64::NAN, |r| r.fused.iter().sum::<f64>() / 3.0);
    let _ = writeln!(
        s,
        "\nEvery subset follows the inverse-variance prediction within {worst:.1} %. As in the paper, \
         which three sensors are used matters little (the three-sensor values span {spread:.0} %, all \
         axes together) and each added sensor lowers the ARW; going from two to four sensors divides it \
         by {:.2} here (sqrt(2) = 1.41 for equal sensors) and by {:.2} in the paper. The absolute level \
         is again about twice the paper's, for the reason given under Table 4.\n",
        two / four,
        (paper::TABLE5_ARW[0].iter().sum::<f64>()) / (paper::TABLE5_ARW[4].iter().sum::<f64>())
    );
}

fn tables23(s: &mut String, rows: &[TurntableRow]) {
    let _ = writeln!(
        s,
        "## Table 2: std of each sensor's z rate on the turntable (deg/s)\n"
    );
    let _ = writeln!(
        s,
        "| rate (deg/s) | Gz1 | Gz2 | Gz3 | Gz4 | paper Gz1 | paper Gz2 | paper Gz3 | paper Gz4 | saturated samples |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} |",
            r.rate_dps,
            r.sensor_sigma[0],
            r.sensor_sigma[1],
            r.sensor_sigma[2],
            r.sensor_sigma[3],
            r.paper_sensor_sigma[0],
            r.paper_sensor_sigma[1],
            r.paper_sensor_sigma[2],
            r.paper_sensor_sigma[3],
            r.saturated_samples
        );
    }
    let sim_lo = rows.iter().map(|r| r.sigma_m).fold(f64::INFINITY, f64::min);
    let sim_hi = rows.iter().map(|r| r.sigma_m).fold(0.0f64, f64::max);
    let (first, last) = (rows.first(), rows.last());
    let var_ratio = |r: &TurntableRow| (r.sigma_m / r.paper_sigma_m).powi(2);
    let t4_arw: f64 = paper::TABLE4_SENSOR_ARW[2].iter().sum::<f64>() / N_IMUS as f64;
    let _ = writeln!(
        s,
        "\nThe simulated std does not depend on the rate (sigma_m {sim_lo:.4} to {sim_hi:.4} deg/s): a \
         white-noise sensor on a perfect turntable adds the same ARW * sqrt(fs) at every rate. The \
         paper's std grows with the rate, from {:.4} to {:.4} deg/s, and single sensors jump (Gz1 from \
         42 deg/s on, Gz4 at 90 deg/s): turntable wobble, vibration and rate-dependent sensor errors that \
         this model does not contain. The white noise of Table 1 gives {:.1} times the paper's variance \
         at {} deg/s but only {:.2} times at {} deg/s. With the ARW of the paper's own Table 4 (mean Gz \
         {t4_arw:.4} deg/sqrt(s)) white noise alone would give {:.4} deg/s, {} of the \
         paper's Table 2 entries: the paper's dynamic noise is mostly not white sensor noise.\n",
        first.map_or(f64::NAN, |r| r.paper_sigma_m),
        rows.iter().map(|r| r.paper_sigma_m).fold(0.0f64, f64::max),
        first.map_or(f64::NAN, var_ratio),
        first.map_or(f64::NAN, |r| r.rate_dps),
        last.map_or(f64::NAN, var_ratio),
        last.map_or(f64::NAN, |r| r.rate_dps),
        t4_arw * 200f64.sqrt(),
        {
            let w = t4_arw * 200f64.sqrt();
            let below = paper::TABLE2_SENSOR_STD_DPS
                .iter()
                .flatten()
                .filter(|v| **v > w)
                .count();
            format!(
                "below {below} of the {}",
                4 * paper::TABLE2_SENSOR_STD_DPS.len()
            )
        }
    );
    let _ = writeln!(
        s,
        "## Table 3: std of the fused z rate for each horizon N (deg/s)\n"
    );
    let mut header = String::from("| rate (deg/s) | sigma_m | paper sigma_m |");
    let mut sep = String::from("|---|---|---|");
    for n in paper::TABLE3_HORIZONS {
        let _ = write!(header, " N = {n}: sim / predicted / paper |");
        sep.push_str("---|");
    }
    let _ = writeln!(s, "{header}\n{sep}");
    for r in rows {
        let _ = write!(
            s,
            "| {} | {:.4} | {:.4} |",
            r.rate_dps, r.sigma_m, r.paper_sigma_m
        );
        for n in paper::TABLE3_HORIZONS {
            let k = n.to_string();
            let paper = r
                .paper_fused_sigma
                .as_ref()
                .and_then(|m| m.get(&k).copied());
            let _ = write!(
                s,
                " {:.4} / {:.4} / {} |",
                r.fused_sigma.get(&k).copied().unwrap_or(f64::NAN),
                r.predicted_fused_sigma.get(&k).copied().unwrap_or(f64::NAN),
                opt(paper, 4)
            );
        }
        s.push('\n');
    }
    let n30 = PAPER_HORIZON.to_string();
    let gain_sim: f64 = rows
        .iter()
        .map(|r| r.sigma_m / r.fused_sigma[&n30])
        .sum::<f64>()
        / rows.len() as f64;
    let paper_rows: Vec<&TurntableRow> = rows
        .iter()
        .filter(|r| r.paper_fused_sigma.is_some())
        .collect();
    let gain_paper: f64 = paper_rows
        .iter()
        .map(|r| r.paper_sigma_m / r.paper_fused_sigma.as_ref().map_or(f64::NAN, |m| m[&n30]))
        .sum::<f64>()
        / paper_rows.len().max(1) as f64;
    let worst = rows
        .iter()
        .flat_map(|r| {
            paper::TABLE3_HORIZONS.iter().map(move |n| {
                pct(
                    r.fused_sigma[&n.to_string()],
                    r.predicted_fused_sigma[&n.to_string()],
                )
                .abs()
            })
        })
        .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "\nThe simulated fused std follows (sum sigma_i^-2)^-1/2 / sqrt(N) within {worst:.1} % at every \
         rate and horizon. At N = 30 it is sigma_m / {gain_sim:.1} here and sigma_m / {gain_paper:.1} in the \
         paper (the 42 deg/s row of the paper's Table 3 is garbled in the available text and left out). \
         The paper's smaller gain fits noise that is common to the four sensors or slower than the \
         0.15 s window (turntable wobble, vibration), which neither layer removes, whereas independent \
         white noise falls by sqrt(4 N).\n"
    );
}

fn fig5(s: &mut String, rows: &[Fig5Row]) {
    let _ = writeln!(s, "## Fig 5: a 0.5 Hz, 45 deg/s sine through the filter\n");
    let _ = writeln!(
        s,
        "| N | attenuation (sim, %) | moving-average gain (%) | filter alone (%) | paper (%) | output amplitude (deg/s) | lag (ms) | group delay (N-1)/(2 fs) (ms) | tracking error amplitude (deg/s) | RMS error incl. noise (deg/s) |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.3} | {} | {:.3} | {:.1} | {:.1} | {:.2} | {:.2} |",
            r.horizon,
            r.attenuation_pct,
            r.theory_pct,
            r.filter_only_pct,
            opt(r.paper_pct, 2),
            r.amplitude_dps,
            r.lag_ms,
            r.theory_lag_ms,
            r.tracking_error_dps,
            r.rms_error_dps
        );
    }
    let worst = rows
        .iter()
        .map(|r| (r.attenuation_pct - r.theory_pct).abs())
        .fold(0.0, f64::max);
    let paper_dev: Vec<String> = rows
        .iter()
        .filter_map(|r| {
            r.paper_pct
                .map(|p| format!("{:+.2} pp at N = {}", p - r.theory_pct, r.horizon))
        })
        .collect();
    let n30 = rows.iter().find(|r| r.horizon == PAPER_HORIZON);
    let _ = writeln!(
        s,
        "\nThe simulated attenuation equals the moving-average gain within {worst:.4} percentage points. \
         The paper's values differ from that gain by {} (it reads them off its Fig 5 and rounds \
         them). The paper chooses N by the amplitude alone, but at N = 30 the output lags by {:.1} ms \
         and the tracking error is {:.1} deg/s, {:.0} times the {:.2} deg/s amplitude loss: the lag, \
         which the paper leaves out, is the real cost of a long horizon.\n",
        paper_dev.join(", "),
        n30.map_or(f64::NAN, |r| r.lag_ms),
        n30.map_or(f64::NAN, |r| r.tracking_error_dps),
        n30.map_or(f64::NAN, |r| r.tracking_error_dps
            / (45.0 - r.amplitude_dps)),
        n30.map_or(f64::NAN, |r| 45.0 - r.amplitude_dps)
    );
}

fn correlation(s: &mut String, rows: &[CorrelationRow], p: &Plan) {
    let _ = writeln!(s, "## Beyond the paper: correlated sensors\n");
    let _ = writeln!(
        s,
        "The paper assumes independent sensors. Here the white noise of every pair of sensors is \
         correlated by rho (static runs of {:.0} min), and layer 1 is either the paper's diagonal \
         (inverse-variance) fuser or the joint GLS fuser that knows rho. ARW is sigma(1 s) of the \
         layer-1 output, deg/sqrt(s), on the z axis (all axes are in results.json).\n",
        p.static_duration_s / 240.0
    );
    let _ = writeln!(
        s,
        "| rho | mean sensor ARW | diagonal fuser: sim / predicted | GLS fuser: sim / predicted | improvement (diagonal) | sqrt(n / (1 + (n-1) rho)) |\n|---|---|---|---|---|---|"
    );
    for r in rows {
        let n = N_IMUS as f64;
        let _ = writeln!(
            s,
            "| {} | {:.5} | {:.5} / {:.5} | {:.5} / {:.5} | {:.2} | {:.2} |",
            r.rho,
            r.sensor_mean_arw[2],
            r.diagonal_fused[2],
            r.diagonal_predicted[2],
            r.gls_fused[2],
            r.gls_predicted[2],
            r.sensor_mean_arw[2] / r.diagonal_fused[2],
            (n / (1.0 + (n - 1.0) * r.rho)).sqrt()
        );
    }
    let worst = rows
        .iter()
        .flat_map(|r| {
            (0..3).flat_map(move |a| {
                [
                    pct(r.diagonal_fused[a], r.diagonal_predicted[a]).abs(),
                    pct(r.gls_fused[a], r.gls_predicted[a]).abs(),
                ]
            })
        })
        .fold(0.0, f64::max);
    let last = rows.last();
    let _ = writeln!(
        s,
        "\nBoth fusers follow their predictions within {worst:.1} % on every axis. Correlation caps what \
         averaging can do: at rho = {} four sensors improve the ARW by {:.2} instead of about 2, and \
         knowing rho (GLS) gains only {:.1} % over the diagonal weights for these nearly equal sensors. \
         Correlated noise between the chips, which a shared board and supply can cause, is the first \
         thing to measure before expecting the paper's sqrt(n).\n",
        last.map_or(f64::NAN, |r| r.rho),
        last.map_or(f64::NAN, |r| r.sensor_mean_arw[2] / r.diagonal_fused[2]),
        last.map_or(f64::NAN, |r| -pct(
            r.gls_predicted[2],
            r.diagonal_predicted[2]
        ))
    );
}

fn digitisation(s: &mut String, d: &Digitisation) {
    let _ = writeln!(s, "## Digitisation: saturation and quantization\n");
    let _ = writeln!(
        s,
        "A 1 Hz sine of {} deg/s about z, beyond the MPU9150's range: the 16-bit words clip at {:.2} and \
         {:.2} deg/s (LSB {:.5} deg/s).\n",
        d.sine_peak_dps, d.reportable_dps[0], d.reportable_dps[1], d.lsb_dps
    );
    let _ = writeln!(
        s,
        "| sensor | saturated fraction | expected (samples beyond the range) | noise std away from the range (deg/s) | expected sqrt(sigma_v^2 + LSB^2/12) |\n|---|---|---|---|---|"
    );
    for i in 0..N_IMUS {
        let _ = writeln!(
            s,
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} |",
            i + 1,
            d.saturated_fraction[i],
            d.expected_fraction[i],
            d.noise_std_dps[i],
            d.expected_noise_std_dps[i]
        );
    }
    let worst_sat = (0..N_IMUS)
        .map(|i| (d.saturated_fraction[i] - d.expected_fraction[i]).abs())
        .fold(0.0, f64::max);
    let worst_q = (0..N_IMUS)
        .map(|i| pct(d.noise_std_dps[i], d.expected_noise_std_dps[i]).abs())
        .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "\nSaturation shows exactly where the sine leaves the reportable range (fractions within {worst_sat:.4} \
         of the samples whose true rate is beyond it; {:.4} of the time in continuous time), and the quantization adds its LSB^2/12 to the white noise (std within \
         {worst_q:.1} % of the expected).\n",
        d.continuous_fraction
    );
}
