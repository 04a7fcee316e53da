//! A robot's configuration as its node reads it: the file, the calibration it names (relative
//! to the file), the robot's limits, and what the servo and the run get from it.

use omniservo::control::LawConfig;
use omniservo_config::{Phi1Source, RobotConfig, RobotConfigError, ROBOT_LIMITS};
use std::path::{Path, PathBuf};

/// A fresh folder for one test.
fn folder(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("omniservo-config-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// OpenCV's calibration of the VMR camera, as OpenCV wrote it.
fn vmr() -> PathBuf {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/calibrations/opencv-omnidir/vmr_omnidir.yml");
    assert!(
        file.is_file(),
        "{} (shared/ beside the repo)",
        file.display()
    );
    file
}

/// The calibration a file names is read relative to the file's folder, with its mount, and
/// the camera is the calibration's (OpenCV's ξ and image size, not the preset's).
#[test]
fn load_reads_the_calibration_the_file_names_beside_it() {
    let dir = folder("calibration");
    std::fs::copy(vmr(), dir.join("cam.yml")).unwrap();
    let file = dir.join("robot.toml");
    std::fs::write(
        &file,
        "[robot.camera]\ncalibration = \"cam.yml\"\nmount = { rotation = 1.5707963267948966 }\n\
         [sim]\nnot_the_robots = \"business\"\n",
    )
    .unwrap();
    let robot = RobotConfig::load(&file).unwrap();
    assert_eq!(
        robot.camera.calibration.as_deref(),
        Some(&*dir.join("cam.yml"))
    );
    let camera = robot.camera();
    assert_eq!(camera.size(), (1024, 768));
    assert_eq!(camera.xi(), Some(1.1626668803623734));
    assert_ne!(camera, RobotConfig::default().camera());
    robot.validate().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

/// A file that is not there, a calibration that is not there, and one not read yet: each an
/// error that names what is missing.
#[test]
fn what_cannot_be_read_is_named() {
    let dir = folder("missing");
    let e = RobotConfig::load(&dir.join("nowhere.toml")).unwrap_err();
    assert!(matches!(e, RobotConfigError::Read { .. }), "{e}");
    assert!(e.to_string().contains("nowhere.toml"), "{e}");
    let file = dir.join("robot.toml");
    std::fs::write(&file, "[robot.camera]\ncalibration = \"absent.yml\"\n").unwrap();
    let e = RobotConfig::load(&file).unwrap_err().to_string();
    assert!(e.contains("absent.yml"), "{e}");
    let unread = RobotConfig::from_toml("[robot.camera]\ncalibration = \"cam.yml\"\n").unwrap();
    let e = unread.validate().unwrap_err().to_string();
    assert!(e.contains("robot.camera.calibration"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// On a robot every unset limit is the robot's default and a set one stays; the simulator's
/// defaults set none (the paper's tables are unlimited).
#[test]
fn a_robot_is_never_driven_unlimited() {
    let unlimited = RobotConfig::default();
    assert_eq!(unlimited.limits.v_max, None);
    let robot = RobotConfig::from_toml("[robot.limits]\nv_max = 0.3\n")
        .unwrap()
        .on_robot();
    assert_eq!(robot.limits.v_max, Some(0.3));
    assert_eq!(robot.limits.omega_max, ROBOT_LIMITS.omega_max);
    assert_eq!(robot.limits.accel_max, ROBOT_LIMITS.accel_max);
    assert_eq!(robot.limits.alpha_max, ROBOT_LIMITS.alpha_max);
    assert_eq!(robot.run(0.0, true, 0.1, 0.5).servo.limits, robot.limits);
}

/// What the servo gets: the law the table names (φ1 told or estimated), a pre-motion of 1 m
/// for images and 0.1 m for exact points unless one is set, and a run that validates.
#[test]
fn the_servo_is_what_the_table_says() {
    let paper = RobotConfig::from_toml("[robot.paper]\ntau = 60\n").unwrap();
    match paper.law_config(0.25) {
        LawConfig::Paper(p) => assert_eq!((p.tau, p.phi1), (60.0, 0.25)),
        other => panic!("{other:?}"),
    }
    let estimated = RobotConfig {
        phi1: Phi1Source::Estimated,
        ..paper.clone()
    };
    assert!(matches!(
        estimated.law_config(0.25),
        LawConfig::PaperEstimatedPhi1(_)
    ));
    let robust = RobotConfig::from_toml("[robot]\nlaw = \"robust\"\n").unwrap();
    assert!(matches!(robust.law_config(0.25), LawConfig::Robust(_)));
    assert_eq!(paper.servo(0.0, true).premotion.distance, 1.0);
    assert_eq!(paper.servo(0.0, false).premotion.distance, 0.1);
    let set = RobotConfig::from_toml("[robot.premotion]\ndistance = 0.4\n").unwrap();
    assert_eq!(set.servo(0.0, true).premotion.distance, 0.4);
    let run = robust.on_robot().run(0.0, true, 0.1, 0.5);
    run.validate().unwrap();
    assert_eq!((run.period_s, run.frame_timeout_s), (0.1, 0.5));
}
