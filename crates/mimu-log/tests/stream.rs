//! The stream decoder: records in any chunking, a mid-stream start, a damaged record, repeated
//! headers, and a log built from the items reads back with `read_bytes`.
use mimu_log::{
    Header, LogWriter, OutputRecord, SensorSample, StreamDecoder, StreamItem, encode_record,
    read_bytes,
};

/// A stream: header, then per frame a frame record and an output record; the header again
/// every `repeat` frames.
fn stream(frames: u32, repeat: u32) -> (Vec<u8>, Vec<u8>, Vec<usize>) {
    let h = Header::new(4, 200_000, 2000, 4, 1, b"stream-test");
    let w = LogWriter::new(Vec::new(), &h, &[]).unwrap();
    let header = w.into_inner();
    let mut s = header.clone();
    let mut starts = Vec::new();
    for k in 0..frames {
        if k > 0 && k % repeat == 0 {
            s.extend_from_slice(&header);
        }
        let mut sensors = [SensorSample::default(); 4];
        sensors[1].gyro = [k as i16, -(k as i16), 7];
        let mut b = [0u8; 84];
        starts.push(s.len());
        encode_record(&mut b, k, 5000 * k as u64, &sensors).unwrap();
        s.extend_from_slice(&b);
        let o = OutputRecord {
            sequence: k,
            timestamp_us: 5000 * k as u64,
            fused_dps: [k as f32 * 0.5, 0.0, -1.0],
            rate_dps: [k as f32 * 0.25, 1.0, 2.0],
            sensors_used: 0b1111,
            filtered: 0b111,
        };
        o.encode(&mut b, 4).unwrap();
        s.extend_from_slice(&b);
    }
    (s, header, starts)
}

fn drain(d: &mut StreamDecoder, items: &mut Vec<StreamItem>) {
    while let Some(i) = d.next_item() {
        items.push(i);
    }
}

#[test]
fn every_record_in_any_chunking_and_repeated_headers_are_skipped() {
    let (s, header, _) = stream(500, 200);
    for chunk in [1usize, 7, 84, 1000] {
        let mut d = StreamDecoder::new();
        let mut items = Vec::new();
        for c in s.chunks(chunk) {
            d.push(c);
            drain(&mut d, &mut items);
        }
        let headers = items
            .iter()
            .filter(|i| matches!(i, StreamItem::Header { .. }))
            .count();
        assert_eq!(headers, 1, "chunk {chunk}");
        let outputs: Vec<u32> = items
            .iter()
            .filter_map(|i| match i {
                StreamItem::Output { record, .. } => Some(record.sequence),
                _ => None,
            })
            .collect();
        assert_eq!(outputs, (0..500).collect::<Vec<_>>());
        assert_eq!((d.crc_errors(), d.skipped_bytes()), (0, 0));
        // the items as a log: header once, then the records
        let mut log = header.clone();
        for i in &items[1..] {
            match i {
                StreamItem::Frame { bytes, .. } | StreamItem::Output { bytes, .. } => {
                    log.extend_from_slice(bytes)
                }
                StreamItem::Header { .. } => unreachable!(),
            }
        }
        let back = read_bytes(&log).unwrap();
        assert!(back.is_clean());
        assert_eq!((back.records.len(), back.outputs.len()), (500, 500));
        assert_eq!(back.outputs[499].fused_dps[0], 249.5);
    }
}

#[test]
fn mid_stream_start_resyncs_on_the_next_record_and_a_damaged_one_is_a_crc_error() {
    let (mut s, _, starts) = stream(300, 200);
    // flip a bit inside frame 50's output record (84 bytes after its frame record)
    s[starts[50] + 84 + 20] ^= 0x10;
    // start listening in the middle of frame 10's frame record
    let mut d = StreamDecoder::new();
    d.push(&s[starts[10] + 30..]);
    let mut items = Vec::new();
    drain(&mut d, &mut items);
    // the first item is frame 10's output record, before any header
    match &items[0] {
        StreamItem::Output { record, .. } => assert_eq!(record.sequence, 10),
        other => panic!("{other:?}"),
    }
    let outputs: Vec<u32> = items
        .iter()
        .filter_map(|i| match i {
            StreamItem::Output { record, .. } => Some(record.sequence),
            _ => None,
        })
        .collect();
    let want: Vec<u32> = (10..300).filter(|&k| k != 50).collect();
    assert_eq!(outputs, want);
    assert_eq!(d.crc_errors(), 1);
    assert_eq!(d.skipped_bytes(), 84 - 30 + 84);
    assert!(items.iter().any(|i| matches!(i, StreamItem::Header { .. })));
    assert!(d.header().is_some());
}
