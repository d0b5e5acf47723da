//! The host side of the self-test: simulates the frames the firmware embeds, runs the same
//! path ([`crate::process_burst`]) and renders them as Rust source. The firmware's build
//! script calls [`vectors`] and [`render`] on the host at every build, so the values the
//! MCU must match always come from the very code it runs.
//!
//! The scenario (seeded, so the file is reproducible): body rate
//! `w(t) = (20 sin(2 pi 0.5 t), 10 cos(2 pi 0.3 t), 45 sin(2 pi 0.5 t))` deg/s, seen by each
//! sensor in its own frame (`y_i = R_i^T w + b_i + v`, white noise of 0.3 deg/s), quantised at
//! 16.4 LSB per deg/s; sensor 2 does not answer in frames 100..=105. Noise comes from the
//! workspace's one generator, [`mimu_core::rng`] (SplitMix64 and Box-Muller in `libm`), so every
//! host renders the same bytes.

use mimu_core::rng::NormalStream;

use crate::{FRAMES, GYRO_LSB_PER_DPS, SENSORS, calibration, chain, process_burst};

/// The embedded frames and their expected outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Vectors {
    /// Per frame, per sensor, the 14 bytes read from 0x3B.
    pub bursts: Vec<[[u8; 14]; SENSORS]>,
    /// Per frame, the mask of sensors that did not answer.
    pub missing: Vec<u8>,
    /// Per frame, the bits of the chain's filtered rate (deg/s, f32).
    pub rate_bits: Vec<[u32; 3]>,
    /// Per frame, the bits of layer 1's fused rate (deg/s, f32).
    pub fused_bits: Vec<[u32; 3]>,
}

fn lsb(x: f64, per_unit: f64) -> i16 {
    libm::round(x * per_unit).clamp(i16::MIN as f64, i16::MAX as f64) as i16
}

/// Simulates the frames.
pub fn scenario(seed: u64) -> (Vec<[[u8; 14]; SENSORS]>, Vec<u8>) {
    simulate(seed, FRAMES, |k| {
        if (100..=105).contains(&k) { 1 << 2 } else { 0 }
    })
}

/// Simulates `frames` frames of the scenario's motion; `gone(k)` is the mask of sensors that
/// do not answer in frame k.
pub fn simulate(
    seed: u64,
    frames: usize,
    gone: impl Fn(usize) -> u8,
) -> (Vec<[[u8; 14]; SENSORS]>, Vec<u8>) {
    let cal = calibration();
    let mut rng = NormalStream::new(seed, 0);
    let mut bursts = Vec::with_capacity(frames);
    let mut missing = Vec::with_capacity(frames);
    let two_pi = 2.0 * core::f64::consts::PI;
    for k in 0..frames {
        let t = k as f64 / 200.0;
        let w = [
            20.0 * libm::sin(two_pi * 0.5 * t),
            10.0 * libm::cos(two_pi * 0.3 * t),
            45.0 * libm::sin(two_pi * 0.5 * t),
        ];
        let mut frame = [[0u8; 14]; SENSORS];
        let gone = gone(k);
        for (i, bytes) in frame.iter_mut().enumerate() {
            if gone >> i & 1 != 0 {
                continue;
            }
            let r = cal[i].rotation.matrix();
            let mut words = [0i16; 7];
            for a in 0..3 {
                // y = R^T w + b + v
                let rt_w: f64 = (0..3).map(|b| r[b][a] as f64 * w[b]).sum();
                let y =
                    rt_w + cal[i].bias_dps[a] as f64 + crate::NOISE_DPS as f64 * rng.next_normal();
                words[4 + a] = lsb(y, GYRO_LSB_PER_DPS);
                words[a] = lsb(
                    if a == 2 { 1.0 } else { 0.0 } + 0.002 * rng.next_normal(),
                    8192.0,
                );
            }
            words[3] = lsb(-10.0 + 0.05 * rng.next_normal(), 340.0); // about 25 degC
            for (j, v) in words.iter().enumerate() {
                bytes[2 * j..2 * j + 2].copy_from_slice(&v.to_be_bytes());
            }
        }
        bursts.push(frame);
        missing.push(gone);
    }
    (bursts, missing)
}

/// The seed of the checked-in vectors.
pub const SEED: u64 = 0x5EED_0006;

/// Simulates the frames and runs the board's path on them.
pub fn vectors() -> Result<Vectors, mimu_core::chain::ChainError> {
    let (bursts, missing) = scenario(SEED);
    let mut c = chain()?;
    let mut rate_bits = Vec::with_capacity(FRAMES);
    let mut fused_bits = Vec::with_capacity(FRAMES);
    for (k, (b, &m)) in bursts.iter().zip(&missing).enumerate() {
        let (_, out) = process_burst(&mut c, b, m, k as u32, 5_000 * k as u64)?;
        rate_bits.push(out.rate_dps.map(f32::to_bits));
        fused_bits.push(out.fused.rate.map(f32::to_bits));
    }
    Ok(Vectors {
        bursts,
        missing,
        rate_bits,
        fused_bits,
    })
}

/// Renders the vectors as Rust source (items only, for `include!`).
pub fn render(v: &Vectors) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let n = v.bursts.len();
    s.push_str("// Self-test vectors: frames the firmware processes and the f32 results the host computed\n");
    s.push_str("// with the same code (mimu_selftest::generate), written by the firmware's build script.\n\n");
    let _ = writeln!(s, "/// Number of frames.\npub const FRAMES: usize = {n};\n");
    s.push_str("/// Per frame, per sensor, the 14 bytes read from register 0x3B.\n");
    let _ = writeln!(s, "pub static BURSTS: [[[u8; 14]; {SENSORS}]; FRAMES] = [");
    for f in &v.bursts {
        s.push('[');
        for b in f {
            s.push('[');
            s.push_str(
                &b.iter()
                    .map(|x| format!("{x}"))
                    .collect::<Vec<_>>()
                    .join(","),
            );
            s.push_str("],");
        }
        s.push_str("],\n");
    }
    s.push_str("];\n\n/// Per frame, the mask of sensors that did not answer.\npub static MISSING: [u8; FRAMES] = [");
    s.push_str(
        &v.missing
            .iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(","),
    );
    s.push_str("];\n\n");
    for (name, doc, rows) in [
        (
            "EXPECTED_RATE",
            "the filtered rate (deg/s) as f32 bits",
            &v.rate_bits,
        ),
        (
            "EXPECTED_FUSED",
            "layer 1's fused rate (deg/s) as f32 bits",
            &v.fused_bits,
        ),
    ] {
        let _ = writeln!(
            s,
            "/// Per frame, {doc}.\npub static {name}: [[u32; 3]; FRAMES] = ["
        );
        for r in rows.iter() {
            let _ = writeln!(s, "[{:#010x},{:#010x},{:#010x}],", r[0], r[1], r[2]);
        }
        s.push_str("];\n\n");
    }
    s.pop();
    s
}

/// The seed of the fault scenario.
pub const FAULT_SEED: u64 = 0x5EED_FA17;

/// The fault scenario's frames and the host's outputs of the fault-tolerant path.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultVectors {
    /// Per frame, per sensor, the 14 bytes read from 0x3B.
    pub bursts: Vec<[[u8; 14]; SENSORS]>,
    /// Per frame, the bits of the fused rate (deg/s, f32).
    pub fused_bits: Vec<[u32; 3]>,
    /// Per frame, the excluded sensor axes (bit 3 i + a).
    pub excluded: Vec<u16>,
}

/// Simulates the fault scenario and runs the board's fault-tolerant path on it.
pub fn fault_vectors() -> Result<FaultVectors, mimu_core::fault::FaultError> {
    use crate::fault::{fault_frame, fault_fuser, scenario};
    let cal = calibration();
    let bursts = scenario(FAULT_SEED);
    let mut fuser = fault_fuser()?;
    let mut fused_bits = Vec::with_capacity(bursts.len());
    let mut excluded = Vec::with_capacity(bursts.len());
    for (k, b) in bursts.iter().enumerate() {
        let f = crate::frame_from_bursts(b, 0, k as u32, 0);
        let (fused, x) = fault_frame(&mut fuser, &cal, &f)?;
        fused_bits.push(fused.rate.map(f32::to_bits));
        excluded.push(x);
    }
    Ok(FaultVectors {
        bursts,
        fused_bits,
        excluded,
    })
}

/// Renders the fault vectors as Rust source (items only, for `include!`).
pub fn render_fault(v: &FaultVectors) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    s.push_str("// Fault self-test vectors (mimu_selftest::generate::fault_vectors).\n\n");
    let _ = writeln!(
        s,
        "/// Number of frames.\npub const FAULT_FRAMES: usize = {};\n",
        v.bursts.len()
    );
    let _ = writeln!(
        s,
        "/// Per frame, per sensor, the 14 bytes read from register 0x3B.\npub static FAULT_BURSTS: [[[u8; 14]; {SENSORS}]; FAULT_FRAMES] = ["
    );
    for f in &v.bursts {
        let _ = writeln!(s, "{f:?},");
    }
    s.push_str("];\n\n/// Per frame, the fused rate (deg/s) as f32 bits.\npub static FAULT_FUSED: [[u32; 3]; FAULT_FRAMES] = [\n");
    for r in &v.fused_bits {
        let _ = writeln!(s, "[{:#010x},{:#010x},{:#010x}],", r[0], r[1], r[2]);
    }
    s.push_str("];\n\n/// Per frame, the excluded sensor axes (bit 3 i + a).\npub static FAULT_EXCLUDED: [u16; FAULT_FRAMES] = [");
    s.push_str(
        &v.excluded
            .iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(","),
    );
    s.push_str("];\n");
    s
}
