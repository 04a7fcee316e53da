//! Wire compatibility (the CDR bytes rmw implementations produce for these layouts), image
//! conversion with its refusals, and the node's stop semantics without any transport.

use byteorder::LittleEndian as LE;
use image::GrayImage;
use omniservo::control::{LawConfig, Premotion, Saturation, ServoConfig};
use omniservo::run::{Phase as RunPhase, RunConfig};
use omniservo::{CameraPreset, Estimator, LawParams, RobustParams, Velocity};
use omniservo_ros::convert::{from_gray, to_gray, ImageError};
use omniservo_ros::msgs::{Covariance, Header, Image, Odometry, Time, Twist};
use omniservo_ros::{Phase, ServoNode, ServoParams};

#[test]
fn twist_is_six_little_endian_doubles() {
    let bytes = cdr_encoding::to_vec::<_, LE>(&Twist::planar(0.25, -0.5)).unwrap();
    let mut want = Vec::new();
    for v in [0.25f64, 0.0, 0.0, 0.0, 0.0, -0.5] {
        want.extend_from_slice(&v.to_le_bytes());
    }
    assert_eq!(bytes, want);
}

#[test]
fn image_has_the_sensor_msgs_layout() {
    let msg = Image {
        header: Header {
            stamp: Time { sec: 7, nanosec: 9 },
            frame_id: "cam".into(),
        },
        height: 2,
        width: 3,
        encoding: "mono8".into(),
        is_bigendian: 0,
        step: 3,
        data: vec![1, 2, 3, 4, 5, 6],
    };
    let bytes = cdr_encoding::to_vec::<_, LE>(&msg).unwrap();
    let mut want = Vec::new();
    want.extend_from_slice(&7i32.to_le_bytes());
    want.extend_from_slice(&9u32.to_le_bytes());
    want.extend_from_slice(&4u32.to_le_bytes());
    want.extend_from_slice(b"cam\0");
    want.extend_from_slice(&2u32.to_le_bytes());
    want.extend_from_slice(&3u32.to_le_bytes());
    want.extend_from_slice(&6u32.to_le_bytes());
    want.extend_from_slice(b"mono8\0");
    want.push(0); // is_bigendian
    want.push(0); // padding to the 4-byte step
    want.extend_from_slice(&3u32.to_le_bytes());
    want.extend_from_slice(&6u32.to_le_bytes());
    want.extend_from_slice(&[1, 2, 3, 4, 5, 6]);
    assert_eq!(bytes, want);
    let (back, _) = cdr_encoding::from_bytes::<Image, LE>(&bytes).unwrap();
    assert_eq!(back, msg);
}

#[test]
fn odometry_round_trips_with_its_fixed_covariances() {
    let mut o = Odometry::default();
    o.pose.covariance = Covariance(std::array::from_fn(|i| i as f64));
    o.twist.twist = Twist::planar(1.0, 2.0);
    o.child_frame_id = "base_link".into();
    let bytes = cdr_encoding::to_vec::<_, LE>(&o).unwrap();
    let (back, _) = cdr_encoding::from_bytes::<Odometry, LE>(&bytes).unwrap();
    assert_eq!(back, o);
    // Two float64[36] without length prefixes, seven + six doubles, the strings and header.
    assert!(bytes.len() >= 2 * 36 * 8 + 13 * 8);
}

#[test]
fn colour_and_padded_rows_convert_and_bad_images_are_refused() {
    let mut rgb = Image {
        height: 1,
        width: 2,
        encoding: "rgb8".into(),
        step: 8,
        data: vec![255, 0, 0, 0, 0, 255, 9, 9],
        ..Image::default()
    };
    let g = to_gray(&rgb).unwrap();
    assert_eq!(g.as_raw(), &vec![76, 29]);
    rgb.encoding = "bgr8".into();
    assert_eq!(to_gray(&rgb).unwrap().as_raw(), &vec![29, 76]);
    let img = GrayImage::from_fn(4, 3, |x, y| image::Luma([(x + 4 * y) as u8]));
    assert_eq!(to_gray(&from_gray(&img, Header::default())).unwrap(), img);
    let bad = |f: &dyn Fn(&mut Image)| {
        let mut m = from_gray(&img, Header::default());
        f(&mut m);
        to_gray(&m).unwrap_err()
    };
    assert!(matches!(
        bad(&|m| m.encoding = "16UC1".into()),
        ImageError::Encoding(_)
    ));
    assert!(matches!(bad(&|m| m.step = 2), ImageError::Step { .. }));
    assert!(matches!(
        bad(&|m| {
            m.data.pop();
        }),
        ImageError::Size { .. }
    ));
    assert!(matches!(bad(&|m| m.width = 0), ImageError::Empty { .. }));
}

fn node() -> ServoNode {
    ServoNode::new(ServoParams {
        camera: CameraPreset::Hyper.camera().into(),
        run: RunConfig {
            servo: ServoConfig {
                law: LawConfig::Paper(LawParams::default()),
                estimator: Estimator::Msac,
                msac: RobustParams::default(),
                failsafe: Default::default(),
                limits: Saturation::default(),
                premotion: Premotion::default(),
            },
            period_s: 0.1,
            frame_timeout_s: 1.0,
        },
        frontend: Default::default(),
    })
}

#[test]
fn the_node_waits_for_a_target_and_stops_once() {
    let mut n = node();
    let img = GrayImage::new(1024, 768);
    assert_eq!(n.on_image(&img, 0.0), None);
    assert_eq!(n.phase(), Phase::WaitingForTarget);
    n.teach();
    assert_eq!(n.on_image(&img, 0.1), None);
    assert_eq!(n.phase(), Phase::Run(RunPhase::WaitingForStart));
    // A black start image matches nothing: the node stops with one zero command, and says why.
    assert_eq!(n.on_image(&img, 0.2), Some(Velocity::ZERO));
    assert_eq!(n.phase(), Phase::Run(RunPhase::Stopped));
    assert!(n.status().reason.as_deref().unwrap().contains("matched"));
    assert_eq!(n.status().reason_kind, Some("images"));
    assert_eq!(n.on_image(&img, 0.3), None);
    assert_eq!(n.stop(0.3, "again"), None);
    // The first cause stands on every status after it.
    assert!(n.status().reason.as_deref().unwrap().contains("matched"));
    assert_eq!(n.status().reason_kind, Some("images"));
}

/// A user's stop says so on the status topic, by kind as well as in words.
#[test]
fn a_requested_stop_is_reported_by_kind() {
    let mut n = node();
    let img = GrayImage::new(1024, 768);
    n.teach();
    assert_eq!(n.on_image(&img, 0.0), None);
    assert_eq!(n.stop(0.0, "stop requested"), Some(Velocity::ZERO));
    assert_eq!(n.phase(), Phase::Run(RunPhase::Stopped));
    assert_eq!(n.status().reason.as_deref(), Some("stop requested"));
    assert_eq!(n.status().reason_kind, Some("requested"));
}

#[test]
fn a_resent_image_is_answered_once() {
    let mut n = node();
    let img = GrayImage::new(1024, 768);
    n.teach();
    assert_eq!(n.on_image(&img, 0.0), None);
    assert_eq!(n.phase(), Phase::Run(RunPhase::WaitingForStart));
    // The same stamp and picture again: no second step of the node, no second answer.
    assert_eq!(n.on_image(&img, 0.0), None);
    assert_eq!(n.phase(), Phase::Run(RunPhase::WaitingForStart));
    // A new image (same stamp, other pixels: a driver that does not stamp) is processed.
    let other = GrayImage::from_pixel(1024, 768, image::Luma([1]));
    assert_eq!(n.on_image(&other, 0.0), Some(Velocity::ZERO));
    assert_eq!(n.phase(), Phase::Run(RunPhase::Stopped));
}
