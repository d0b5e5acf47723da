//! Header: round trip, extensions, and a typed error for every kind of bad header.
use mimu_log::{EXTENSION_NOTE, Extension, Header, HeaderError, read_bytes};

fn header() -> Header {
    Header::new(4, 200_000, 2000, 4, 1, b"lpc1768-r1")
}

#[test]
fn round_trip_with_extensions() {
    let ext = [
        Extension {
            kind: EXTENSION_NOTE,
            payload: b"static 2 h",
        },
        Extension {
            kind: 0x7777,
            payload: &[1, 2, 3],
        },
    ];
    let mut buf = [0u8; 256];
    let n = header().encode(&ext, &mut buf).unwrap();
    assert_eq!(n, 64 + 4 + 10 + 4 + 3);
    let log = read_bytes(&buf[..n]).unwrap();
    assert_eq!(log.header, header());
    assert_eq!(log.header_len, n);
    assert_eq!(log.extensions.len(), 2);
    assert_eq!(log.extensions[1].kind, 0x7777);
    assert_eq!(log.extensions[1].payload, [1, 2, 3]);
    assert!(log.records.is_empty() && log.is_clean());
}

#[test]
fn fixed_layout_offsets() {
    let mut buf = [0u8; 64];
    header().encode(&[], &mut buf).unwrap();
    assert_eq!(&buf[0..8], b"MIMULOG\0");
    assert_eq!(buf[8..10], [1, 1]);
    assert_eq!(u16::from_le_bytes([buf[10], buf[11]]), 64);
    assert_eq!(u16::from_le_bytes([buf[12], buf[13]]), 84);
    assert_eq!(buf[14], 4);
    assert_eq!(u32::from_le_bytes(buf[16..20].try_into().unwrap()), 200_000);
    assert_eq!(u16::from_le_bytes([buf[20], buf[21]]), 2000);
    assert_eq!(buf[22], 4);
    assert_eq!(&buf[24..34], b"lpc1768-r1");
}

#[test]
fn every_bad_header_is_a_typed_error() {
    let mut good = [0u8; 64];
    header().encode(&[], &mut good).unwrap();
    assert_eq!(
        read_bytes(&good[..30]).unwrap_err(),
        HeaderError::Truncated {
            needed: 64,
            available: 30
        }
    );
    let mut b = good;
    b[0] = b'X';
    assert_eq!(read_bytes(&b).unwrap_err(), HeaderError::BadMagic);
    let mut b = good;
    b[8] = 2;
    assert_eq!(
        read_bytes(&b).unwrap_err(),
        HeaderError::UnsupportedVersion { major: 2, minor: 1 }
    );
    let mut b = good;
    b[16] ^= 1;
    assert!(matches!(
        read_bytes(&b).unwrap_err(),
        HeaderError::CrcMismatch { offset: 60, .. }
    ));
    // A bad field with a correct CRC.
    let h = Header {
        gyro_full_scale_dps: 300,
        ..header()
    };
    let fixed = h.fixed_bytes(64);
    let mut b = [0u8; 64];
    b[..60].copy_from_slice(&fixed);
    let crc = mimu_log::crc::crc32(&b[..60]);
    b[60..].copy_from_slice(&crc.to_le_bytes());
    let e = read_bytes(&b).unwrap_err();
    assert_eq!(
        e,
        HeaderError::BadField {
            field: "gyro_full_scale_dps",
            offset: 20,
            value: 300
        }
    );
    assert_eq!(
        e.to_string(),
        "header field `gyro_full_scale_dps` at offset 20 has invalid value 300"
    );
}

#[test]
fn minor_versions_are_accepted() {
    let mut b = [0u8; 64];
    header().encode(&[], &mut b).unwrap();
    b[9] = 7;
    let crc = mimu_log::crc::crc32(&b[..60]);
    b[60..].copy_from_slice(&crc.to_le_bytes());
    assert_eq!(read_bytes(&b).unwrap().header, header());
}

#[test]
fn scales_follow_the_register_map() {
    let mut h = header();
    for (fs, lsb) in [(250u16, 131.0f32), (500, 65.5), (1000, 32.8), (2000, 16.4)] {
        h.gyro_full_scale_dps = fs;
        assert_eq!(h.gyro_dps_per_lsb(), 1.0 / lsb);
    }
    for (fs, lsb) in [(2u8, 16384.0f32), (4, 8192.0), (8, 4096.0), (16, 2048.0)] {
        h.accel_full_scale_g = fs;
        assert_eq!(h.accel_g_per_lsb(), 1.0 / lsb);
    }
}

#[test]
fn invalid_headers_are_not_written() {
    let mut buf = [0u8; 64];
    let h = Header {
        sensor_count: 33,
        ..header()
    };
    assert!(matches!(
        h.encode(&[], &mut buf),
        Err(HeaderError::BadField {
            field: "sensor_count",
            ..
        })
    ));
    let h = Header {
        sensor_count: 0,
        ..header()
    };
    assert!(h.encode(&[], &mut buf).is_err());
}

#[test]
fn the_no_accelerometer_flag_round_trips_and_an_unknown_flag_is_refused() {
    let mut h = header();
    assert!(h.has_accel());
    h.flags |= mimu_log::FLAG_NO_ACCEL;
    let mut buf = [0u8; 64];
    h.encode(&[], &mut buf).unwrap();
    assert_eq!(buf[15], 1);
    let log = read_bytes(&buf).unwrap();
    assert_eq!(log.header, h);
    assert!(!log.header.has_accel());
    // a bit this version does not define: refused by name and offset (the CRC recomputed)
    h.flags = 0x82;
    assert!(h.encode(&[], &mut buf).is_err());
    let mut b = [0u8; 64];
    header().encode(&[], &mut b).unwrap();
    b[15] = 0x82;
    let crc = mimu_log::crc::crc32(&b[..60]);
    b[60..64].copy_from_slice(&crc.to_le_bytes());
    let e = read_bytes(&b).unwrap_err();
    assert!(format!("{e}").contains("flags"), "{e}");
}
