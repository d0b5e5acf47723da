//! The board's fault-tolerant path on the fault scenario: the stuck sensor and the jumping one
//! are left out, the others kept, and the fused rate stays on the truth.
use mimu_selftest::fault::{JUMP_FROM, STUCK_FROM};
use mimu_selftest::generate::{fault_vectors, render_fault};

#[test]
fn the_stuck_and_the_jumping_sensor_are_left_out() {
    let v = fault_vectors().unwrap();
    let changes: Vec<(usize, u16)> = (0..v.excluded.len())
        .filter(|&k| k == 0 || v.excluded[k] != v.excluded[k - 1])
        .map(|k| (k, v.excluded[k]))
        .collect();
    println!("exclusion changes (frame, mask): {changes:?}");
    assert_eq!(render_fault(&v), render_fault(&fault_vectors().unwrap()));
    let first = |mask: u16| v.excluded.iter().position(|&x| x & mask == mask);
    // nothing before the faults
    assert!(v.excluded[..STUCK_FROM].iter().all(|&x| x == 0));
    // sensor 1 (bits 3..6), stuck: out within the stuck run of 20 samples and a few more
    let s1 = first(0b111 << 3).expect("stuck sensor excluded");
    assert!(
        (STUCK_FROM..=STUCK_FROM + 25).contains(&s1),
        "stuck excluded at {s1}"
    );
    // sensor 3 (bits 9..12) jumps by 6 deg/s = 20 sigma: out within a few samples
    let s3 = first(0b111 << 9).expect("jumping sensor excluded");
    assert!(
        (JUMP_FROM..=JUMP_FROM + 10).contains(&s3),
        "jump excluded at {s3}"
    );
    // sensors 0 and 2 never
    assert!(v.excluded.iter().all(|&x| x & (0b111 | 0b111 << 6) == 0));
    // at the end, the fused z rate is on the truth 45 sin(2 pi 0.5 t) within 5 sigma of one
    // sensor's noise (0.3 deg/s) over the two sensors left
    let two_pi = 2.0 * std::f64::consts::PI;
    for k in JUMP_FROM + 10..v.fused_bits.len() {
        let z = f32::from_bits(v.fused_bits[k][2]) as f64;
        let truth = 45.0 * (two_pi * 0.5 * k as f64 / 200.0).sin();
        assert!(
            (z - truth).abs() < 5.0 * 0.3 / 2f64.sqrt(),
            "frame {k}: {z} vs {truth}"
        );
    }
}
