//! The bag layer on its own: a recording reads back message for message, a cut one up to the
//! cut; rosbag2's SQLite tables read as written; compressed images decode or are refused with
//! their reason; stamps and REP 103 poses convert both ways. (Against an independent bag
//! implementation: crates/omniservo-cli/tests/bags.rs, PyPI rosbags.)

use image::GrayImage;
use omniservo::Pose2;
use omniservo_ros::bag::{self, record::TARGET_TOPIC, BagError, RecordTopics, Recorder};
use omniservo_ros::convert::{compressed_to_gray, from_gray, from_rep103, to_rep103, ImageError};
use omniservo_ros::msgs::{CompressedImage, Header, Image, Odometry, Time, Twist};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-bag-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn topics() -> RecordTopics {
    RecordTopics {
        image: "/camera/image_raw".into(),
        cmd_vel: "/cmd_vel".into(),
        status: "/omniservo/status".into(),
        command: "/omniservo/command".into(),
        odom: "/odom".into(),
    }
}

fn picture(seed: u8) -> GrayImage {
    GrayImage::from_fn(64, 48, |x, y| {
        image::Luma([(x as u8).wrapping_mul(3) ^ (y as u8).wrapping_add(seed)])
    })
}

fn stamped(img: &GrayImage, t: f64) -> Image {
    from_gray(
        img,
        Header {
            stamp: Time::from_seconds(t),
            frame_id: "camera".into(),
        },
    )
}

/// (topic, type, CDR bytes) of messages.
type Messages = Vec<(String, String, Vec<u8>)>;

/// Every message in the bag, and how reading ended.
fn read_all(path: &Path) -> (Messages, Result<usize, BagError>) {
    let mut out = Vec::new();
    let result = bag::visit(path, &mut |m| {
        out.push((
            m.topic.to_string(),
            m.type_name.to_string(),
            m.data.to_vec(),
        ));
        ControlFlow::Continue(())
    });
    (out, result)
}

fn record(path: &Path, frames: usize, every: usize) {
    let mut rec = Recorder::create(path, &topics(), every).unwrap();
    rec.target(&picture(0));
    for k in 0..frames {
        rec.image(&stamped(&picture(k as u8 + 1), 0.1 * k as f64));
        rec.command(&Twist::planar(0.1 * k as f64, -0.01 * k as f64));
        rec.status(&format!("{{\"k\": {k}}}"));
    }
    rec.order("stop");
    let counts = rec.finish().unwrap();
    assert_eq!(counts.images, frames.div_ceil(every));
    assert_eq!(counts.commands, frames);
}

#[test]
fn a_recording_reads_back_message_for_message() {
    let path = tmp("round.mcap");
    record(&path, 12, 1);
    let (msgs, result) = read_all(&path);
    assert_eq!(result.unwrap(), 1 + 12 * 3 + 1);
    assert_eq!(msgs[0].0, TARGET_TOPIC);
    let target: Image = bag::decode(&msgs[0].2).unwrap();
    assert_eq!(target.data, picture(0).into_raw());
    let images: Vec<Image> = msgs
        .iter()
        .filter(|m| m.0 == "/camera/image_raw")
        .map(|m| {
            assert_eq!(m.1, "sensor_msgs/msg/Image");
            bag::decode(&m.2).unwrap()
        })
        .collect();
    assert_eq!(images.len(), 12);
    for (k, img) in images.iter().enumerate() {
        assert_eq!(*img, stamped(&picture(k as u8 + 1), 0.1 * k as f64));
    }
    let twists: Vec<Twist> = msgs
        .iter()
        .filter(|m| m.1 == "geometry_msgs/msg/Twist")
        .map(|m| bag::decode(&m.2).unwrap())
        .collect();
    assert_eq!(twists[5], Twist::planar(0.5, -0.05));
    let last: String = bag::decode(&msgs.last().unwrap().2).unwrap();
    assert_eq!(last, "stop");
}

#[test]
fn a_decimated_recording_keeps_every_nth_image() {
    let path = tmp("every3.mcap");
    record(&path, 10, 3);
    let (msgs, _) = read_all(&path);
    let stamps: Vec<f64> = msgs
        .iter()
        .filter(|m| m.0 == "/camera/image_raw")
        .map(|m| bag::decode::<Image>(&m.2).unwrap().header.stamp.seconds())
        .collect();
    assert_eq!(stamps.len(), 4);
    assert!((stamps[1] - 0.3).abs() < 1e-9, "{stamps:?}");
}

#[test]
fn a_cut_recording_reads_up_to_the_cut_then_names_it() {
    // Frames of 400×300: several chunks (the writer cuts them at ~768 kB), so that half the
    // file holds whole chunks.
    let path = tmp("whole.mcap");
    let mut rec = Recorder::create(&path, &topics(), 1).unwrap();
    for k in 0..30 {
        let big = GrayImage::from_fn(400, 300, |x, y| image::Luma([(x ^ y) as u8 ^ k]));
        rec.image(&stamped(&big, 0.1 * f64::from(k)));
        rec.command(&Twist::planar(0.1, 0.0));
    }
    rec.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let cut = tmp("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (msgs, result) = read_all(&cut);
    match result {
        Err(BagError::Record { read, .. }) => assert_eq!(read, msgs.len()),
        other => panic!("{other:?}"),
    }
    assert!(msgs.len() > 5 && msgs.len() < 60, "{}", msgs.len());
    // Nothing but garbage: refused as no MCAP at all.
    let junk = tmp("junk.mcap");
    std::fs::write(&junk, b"\x89MCAP0\r\nnot really").unwrap();
    assert!(read_all(&junk).1.is_err());
    let missing = tmp("missing.mcap");
    assert!(matches!(read_all(&missing).1, Err(BagError::Open { .. })));
}

/// A `.db3` laid out as rosbag2 writes it (the tables every metadata version shares).
fn sqlite_bag(path: &Path, format: &str) {
    let _ = std::fs::remove_file(path);
    let db = rusqlite::Connection::open(path).unwrap();
    db.execute_batch(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
           serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
         CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
           timestamp INTEGER NOT NULL, data BLOB NOT NULL);",
    )
    .unwrap();
    db.execute(
        "INSERT INTO topics VALUES (1, '/cmd_vel', 'geometry_msgs/msg/Twist', ?1, '')",
        [format],
    )
    .unwrap();
    // Inserted out of order: the reader sorts by timestamp.
    for (id, t, v) in [(1, 300, 0.3), (2, 100, 0.1), (3, 200, 0.2)] {
        db.execute(
            "INSERT INTO messages VALUES (?1, 1, ?2, ?3)",
            rusqlite::params![id, t, bag::encode(&Twist::planar(v, 0.0))],
        )
        .unwrap();
    }
}

#[test]
fn sqlite_bags_read_in_timestamp_order_and_refuse_other_serializations() {
    let path = tmp("plain.db3");
    sqlite_bag(&path, "cdr");
    let mut seen = Vec::new();
    bag::visit(&path, &mut |m| {
        let t: Twist = bag::decode(m.data).unwrap();
        seen.push((m.log_time_ns, t.linear.x));
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(seen, vec![(100, 0.1), (200, 0.2), (300, 0.3)]);
    let json = tmp("json.db3");
    sqlite_bag(&json, "json");
    let err = read_all(&json).1.unwrap_err().to_string();
    assert!(
        err.contains("topic /cmd_vel: serialization format 'json'"),
        "{err}"
    );
    let text = tmp("text.db3");
    std::fs::write(&text, "not a database").unwrap();
    let err = read_all(&text).1.unwrap_err().to_string();
    assert!(
        err.contains("cannot read it as a rosbag2 SQLite file: file is not a database"),
        "{err}"
    );
}

#[test]
fn a_rosbag2_folder_reads_its_split_files_in_number_order() {
    let dir = tmp("split");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for k in [10, 2, 1] {
        sqlite_bag(&dir.join(format!("split_{k}.db3")), "cdr");
    }
    std::fs::write(dir.join("metadata.yaml"), "rosbag2_bagfile_information: {}").unwrap();
    let files = bag::storage_files(&dir).unwrap();
    let names: Vec<_> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_owned())
        .collect();
    assert_eq!(names, ["split_1.db3", "split_2.db3", "split_10.db3"]);
    assert_eq!(read_all(&dir).1.unwrap(), 9);
}

#[test]
fn a_folder_compressed_by_rosbag2_is_refused_with_what_to_do() {
    let dir = tmp("zstd");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("zstd_0.mcap.zstd"), b"(zstd)").unwrap();
    std::fs::write(
        dir.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  compression_format: zstd\n  compression_mode: FILE\n",
    )
    .unwrap();
    let err = bag::storage_files(&dir).unwrap_err().to_string();
    assert!(
        err.contains("per file") && err.contains("ros2 bag decompress"),
        "{err}"
    );
}

#[test]
fn corrupt_cdr_is_an_error_not_a_panic() {
    let good = bag::encode(&stamped(&picture(1), 1.0));
    for n in [0, 3, 4, 9, good.len() / 2, good.len() - 1] {
        assert!(bag::decode::<Image>(&good[..n]).is_err(), "{n} bytes");
    }
    let mut wrong = good.clone();
    wrong[1] = 0x07;
    assert!(bag::decode::<Image>(&wrong)
        .unwrap_err()
        .contains("encapsulation"));
    assert!(bag::decode::<Odometry>(&bag::encode(&Twist::planar(1.0, 0.0))).is_err());
}

fn compressed(img: &GrayImage, format: image::ImageFormat, name: &str) -> CompressedImage {
    let mut data = std::io::Cursor::new(Vec::new());
    img.write_to(&mut data, format).unwrap();
    CompressedImage {
        header: Header::default(),
        format: name.into(),
        data: data.into_inner(),
    }
}

#[test]
fn compressed_images_decode_by_their_format_or_say_why_not() {
    let img = picture(7);
    let png = compressed(&img, image::ImageFormat::Png, "png");
    assert_eq!(compressed_to_gray(&png).unwrap(), img);
    // image_transport's spelling, and a lossy codec: close to the picture, not equal.
    let smooth = GrayImage::from_fn(64, 48, |x, y| image::Luma([(2 * x + y) as u8]));
    let jpeg = compressed(
        &smooth,
        image::ImageFormat::Jpeg,
        "mono8; jpeg compressed mono8",
    );
    let back = compressed_to_gray(&jpeg).unwrap();
    let worst = back
        .pixels()
        .zip(smooth.pixels())
        .map(|(a, b)| a.0[0].abs_diff(b.0[0]))
        .max()
        .unwrap();
    assert!(worst <= 8, "{worst}");
    let tiff = CompressedImage {
        format: "tiff".into(),
        ..png.clone()
    };
    assert_eq!(
        compressed_to_gray(&tiff),
        Err(ImageError::Format("tiff".into()))
    );
    let broken = CompressedImage {
        data: png.data[..png.data.len() / 3].to_vec(),
        ..png
    };
    assert!(matches!(
        compressed_to_gray(&broken),
        Err(ImageError::Decode { .. })
    ));
}

#[test]
fn stamps_round_to_the_nanosecond() {
    assert_eq!(
        Time::from_seconds(0.999_999_999_9),
        Time { sec: 1, nanosec: 0 }
    );
    assert_eq!(
        Time::from_seconds(-0.25),
        Time {
            sec: -1,
            nanosec: 750_000_000
        }
    );
    for t in [0.0, 0.1, 2.3, 1_234.000_000_001] {
        assert!((Time::from_seconds(t).seconds() - t).abs() < 1e-9, "{t}");
    }
}

#[test]
fn rep103_poses_convert_both_ways() {
    let p = Pose2::from_degrees(1.0, -3.0, 20.0);
    let rep = to_rep103(&p);
    assert_eq!((rep.position.x, rep.position.y), (-3.0, -1.0));
    assert!((rep.orientation.to_yaw() - p.phi).abs() < 1e-12);
    let back = from_rep103(&rep);
    assert!((back.x - p.x).abs() < 1e-12 && (back.y - p.y).abs() < 1e-12);
    assert!((back.phi - p.phi).abs() < 1e-12);
    // Driving forward (our +y at φ = 0) is REP 103's +x.
    assert_eq!(
        to_rep103(&Pose2::from_degrees(0.0, 1.0, 0.0)).position.x,
        1.0
    );
}
