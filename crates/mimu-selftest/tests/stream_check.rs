//! The stream check: the board's stream of the self-test scenario (made here with the same
//! code the QEMU image runs) passes, joined mid-stream too; one changed output fails it.
use mimu_log::read_bytes;
use mimu_selftest::generate::{SEED, scenario};
use mimu_selftest::stream::{FRAME_BYTES, header};
use mimu_selftest::verify::check_log;
use mimu_selftest::{FRAMES, HORIZON, chain, process_burst};

/// A log as `mimu record` writes it: the header, then frames `first..first + n` of the looped
/// scenario (the chain having run from frame 0).
fn recorded(first: u32, n: u32) -> Vec<u8> {
    let (bursts, missing) = scenario(SEED);
    let mut head = [0u8; 96];
    let len = header(&mut head, b"qemu-stream", None).unwrap();
    let mut log = head[..len].to_vec();
    let mut c = chain().unwrap();
    let mut buf = [0u8; FRAME_BYTES];
    for seq in 0..first + n {
        let k = seq as usize % FRAMES;
        let (f, out) =
            process_burst(&mut c, &bursts[k], missing[k], seq, 5_000 * seq as u64).unwrap();
        let m = mimu_selftest::stream::frame_records(&mut buf, &f, &out, 0b1111, true).unwrap();
        if seq >= first {
            log.extend_from_slice(&buf[..m]);
        }
    }
    log
}

#[test]
fn the_boards_stream_matches_from_the_start_and_mid_stream() {
    let c = check_log(&read_bytes(&recorded(0, 450)).unwrap()).unwrap();
    assert_eq!(
        (c.frames, c.fused_compared, c.filtered_compared),
        (450, 450, 450)
    );
    assert_eq!((c.mismatches, c.unpaired), (0, 0));
    // joined at frame 333: filtered rates compared once the window is the host's too
    let c = check_log(&read_bytes(&recorded(333, 100)).unwrap()).unwrap();
    assert_eq!(
        (c.fused_compared, c.filtered_compared),
        (100, 100 - HORIZON + 1)
    );
    assert_eq!(c.mismatches, 0);
}

#[test]
fn one_changed_bit_in_an_output_fails() {
    let mut bytes = recorded(0, 100);
    // frame 40's output record: fused x, lowest bit; recompute its CRC
    let at = bytes.len() - 60 * FRAME_BYTES + 84;
    bytes[at + 16] ^= 1;
    let crc = mimu_log::crc::crc32(&bytes[at..at + 80]);
    bytes[at + 80..at + 84].copy_from_slice(&crc.to_le_bytes());
    let c = check_log(&read_bytes(&bytes).unwrap()).unwrap();
    assert_eq!((c.mismatches, c.first_mismatch), (1, Some(40)));
}
