//! Every reader, fed arbitrary or damaged bytes from a file: an error or frames, never a panic,
//! and always an end.
use mimu_io::openshoe::encode_packet;
use mimu_io::{Frame, ReadOptions, open_log};
use proptest::prelude::*;

fn read_everything(bytes: &[u8], name: &str) {
    let path = std::env::temp_dir().join(format!("mimu-np-{}-{name}", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    if let Ok(mut reader) = open_log(
        std::slice::from_ref(&path),
        &ReadOptions {
            rate_hz: Some(100.0),
            ..Default::default()
        },
    ) {
        let mut frame = Frame::for_meta(reader.meta());
        let mut n = 0u64;
        while let Ok(true) = reader.next_frame(&mut frame) {
            n += 1;
            assert!(n <= bytes.len() as u64 + 1);
        }
    }
    std::fs::remove_file(path).ok();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        read_everything(&bytes, "any");
    }

    #[test]
    fn damaged_openshoe_streams(flips in proptest::collection::vec((0usize..600, any::<u8>()), 0..12), cut in 0usize..600) {
        let mut bytes = Vec::new();
        for k in 0..10u32 {
            bytes.extend_from_slice(&encode_packet(k as u16, k * 320_000, &[[1, 2, 3, 4, 5, 6]; 4]));
        }
        for (at, v) in flips {
            if at < bytes.len() { bytes[at] ^= v; }
        }
        bytes.truncate(cut);
        read_everything(&bytes, "openshoe");
    }

    #[test]
    fn damaged_mcap_files(flips in proptest::collection::vec((0usize..4000, any::<u8>()), 1..8)) {
        let mut bytes = Vec::new();
        {
            let mut w = mcap::WriteOptions::new().compression(None).create(std::io::Cursor::new(&mut bytes)).unwrap();
            let schema = w.add_schema("sensor_msgs/msg/Imu", "ros2msg", b"").unwrap();
            let ch = w.add_channel(schema, "/imu", "cdr", &Default::default()).unwrap();
            for k in 0..10u32 {
                let data = mimu_io::mcap_imu::encode_imu(1, k * 10_000_000, "i", [0.1, 0.2, 0.3], [0.0, 0.0, 9.8]);
                let header = mcap::records::MessageHeader { channel_id: ch, sequence: k, log_time: u64::from(k), publish_time: u64::from(k) };
                w.write_to_known_channel(&header, &data).unwrap();
            }
            w.finish().unwrap();
        }
        for (at, v) in flips {
            let at = at % bytes.len();
            bytes[at] ^= v;
        }
        read_everything(&bytes, "mcap");
    }

    #[test]
    fn arbitrary_bytes_after_the_ros_bag_and_sqlite_magic(bytes in proptest::collection::vec(any::<u8>(), 0..600), sqlite in any::<bool>()) {
        let magic: &[u8] = if sqlite { mimu_io::ros2_bag::SQLITE_MAGIC } else { mimu_io::ros1_bag::MAGIC };
        read_everything(&[magic, &bytes].concat(), "rosmagic");
    }

    #[test]
    fn damaged_ros1_bags(flips in proptest::collection::vec((0usize..1 << 20, any::<u8>()), 1..8), cut in 0usize..1 << 20, which in 0usize..3) {
        let name = ["ros1.bag", "ros1_bz2.bag", "ros1_lz4.bag"][which];
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/bags").join(name);
        let mut bytes = std::fs::read(&path).expect("the repository's test bags");
        for (at, v) in flips {
            let at = at % bytes.len();
            bytes[at] ^= v;
        }
        bytes.truncate(cut % (bytes.len() + 1));
        read_everything(&bytes, "ros1");
    }

    #[test]
    fn arbitrary_text_csv(body in "[0-9a-zA-Z.,#=\\-\n ]{0,300}", header in prop::sample::select(vec![
        "t,imu0.gx,imu0.gy,imu0.gz\n", "t,gx,gy,gz,ax,ay,az\n", "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1]\n", "n_samples,gyr_x,gyr_y,gyr_z\n",
    ])) {
        read_everything(format!("{header}{body}").as_bytes(), "csv");
    }
}
