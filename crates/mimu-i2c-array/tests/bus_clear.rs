//! A sensor holding SDA low: the master runs the bus clear (nine SCL pulses, STOP), retries,
//! and marks a sensor that still holds the line missing for that frame.
mod common;
use common::*;
use mimu_i2c_array::Acquisition;
use mimu_i2c_array::sim::{Glitch, Target};
use mimu_log::Status;
use mpu9150::Address;

#[test]
fn a_target_stuck_mid_read_is_clocked_free_and_read() {
    // sensor 1 was sending 0x00 when the master was reset: it holds SDA low
    let (w, mut m) = array::<4>(10, |t: &mut Vec<Target>| t[1].hang_mid_read(0x00));
    let mut out = [[0xFFu8; 14]; 4];
    let r = m.read_all(0x68, 0x3B, &mut out).unwrap();
    assert_eq!(r.held_low, 0b0010);
    assert_eq!(r.missing, 0);
    assert_eq!(r.bit_error, 0);
    for (i, o) in out.iter().enumerate() {
        assert_eq!(*o, be(words(i)), "sensor {i}");
    }
    // the clear clocked all four lanes: sensor 1 sampled 9 more edges than the others
    let w = w.borrow();
    assert_eq!(w.targets[1].edges_ns.len(), w.targets[0].edges_ns.len() + 8);
    // and the next read needs no clear
    drop(w);
    let r = m.read_all(0x68, 0x3B, &mut out).unwrap();
    assert_eq!((r.held_low, r.missing), (0, 0));
}

#[test]
fn a_target_mid_read_that_releases_sda_needs_no_clear() {
    // the same hang while sending 0xFF: a 1 releases SDA, so nothing is held, and the START
    // of the read resets the target
    let (_w, mut m) = array::<2>(10, |t: &mut Vec<Target>| t[0].hang_mid_read(0xFF));
    let mut out = [[0u8; 14]; 2];
    let r = m.read_all(0x68, 0x3B, &mut out).unwrap();
    assert_eq!((r.held_low, r.missing, r.bit_error), (0, 0, 0));
    assert_eq!(out[0], be(words(0)));
}

#[test]
fn a_line_held_for_good_is_missing_for_the_frame_and_the_others_are_read() {
    let (w, m) = array::<4>(10, |_: &mut Vec<Target>| {});
    w.borrow_mut().glitches.push(Glitch {
        lane: 2,
        from_ns: 0,
        to_ns: u64::MAX,
    });
    let mut acq: Acquisition<_, _, 4> = Acquisition::new(m, Address::Ad0Low).unwrap();
    for seq in 0..2 {
        let f = acq.frame(seq, 0).unwrap();
        assert_eq!(f.sensors[2].status, Status::MISSING, "frame {seq}");
        for i in [0, 1, 3] {
            // OK, then STALE: the simulated data do not change
            assert!(
                !f.sensors[i].status.contains(Status::MISSING),
                "frame {seq} sensor {i}"
            );
            assert_eq!(f.sensors[i].gyro, [words(i)[4], words(i)[5], words(i)[6]]);
        }
    }
    // released again: the next frame reads it
    w.borrow_mut().glitches.clear();
    let f = acq.frame(2, 0).unwrap();
    assert!(!f.sensors[2].status.contains(Status::MISSING));
    assert_eq!(f.sensors[2].gyro, [words(2)[4], words(2)[5], words(2)[6]]);
}
