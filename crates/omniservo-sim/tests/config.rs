//! TOML configuration: every table parses, bad values are named, arbitrary text never panics.

use omniservo_sim::{Config, ConfigError};
use proptest::prelude::*;

#[test]
fn defaults_round_trip_through_toml() {
    let c = Config::default();
    let text = toml::to_string(&c).unwrap();
    assert_eq!(Config::from_toml(&text).unwrap(), c);
}

#[test]
fn a_partial_file_sets_only_its_fields() {
    let c = Config::from_toml(
        "[robot.paper]\ntau = 60\nstop = { rule = \"t122_below\", threshold = 0.001, seconds = 30 }\n\
         [robot.limits]\nv_max = 0.3\n[robot.camera]\npreset = \"para\"\n[robot.premotion]\ndistance = 1.0\n\
         [robot.frontend.lk]\nlevels = 4\n[sim]\nnoise_px = 1.0\n",
    )
    .unwrap();
    assert_eq!(c.robot.paper.tau, 60.0);
    assert_eq!(c.robot.limits.v_max, Some(0.3));
    assert_eq!(c.sim.noise_px, 1.0);
    assert_eq!(c.robot.camera.preset, omniservo::CameraPreset::Para);
    assert_eq!(c.robot.premotion.distance, Some(1.0));
    assert_eq!(c.robot.frontend.lk.levels, 4);
    assert_eq!(c.robot.paper.k1, Config::default().robot.paper.k1);
}

/// The robot's node reads the same file as the simulator: its `[robot]` table is the one the
/// simulator runs, and the `[sim]` beside it is not the robot's business.
#[test]
fn the_robot_reads_the_robot_table_of_a_simulator_file() {
    let text = "[robot]\nlaw = \"robust\"\nestimator = \"msac\"\n[robot.limits]\nv_max = 0.3\n\
                [sim]\nnoise_px = 1.0\npoints = 40\n";
    let robot = omniservo_config::RobotConfig::from_toml(text).unwrap();
    assert_eq!(robot, Config::from_toml(text).unwrap().robot);
    let e = omniservo_config::RobotConfig::from_toml("[world]\nx = 1\n").unwrap_err();
    assert!(e.to_string().contains("world"), "{e}");
}

/// A file written before the `[robot]` table fails in one line naming where its key went.
#[test]
fn old_keys_name_their_new_place() {
    let cases = [
        ("[law]\ntau = 60\n", "law: moved to robot.paper"),
        (
            "[law.saturation]\nv_max = 0.3\n",
            "law.saturation: moved to robot.limits",
        ),
        ("[robust]\nv_max = 0.3\n", "robust: moved to robot.robust"),
        (
            "[failsafe]\nhold_s = 1\n",
            "failsafe: moved to robot.failsafe",
        ),
        (
            "[sim]\ncontroller = \"robust\"\n",
            "sim.controller: moved to robot.law",
        ),
        (
            "[sim]\nestimator = \"msac\"\n",
            "sim.estimator: moved to robot.estimator",
        ),
        ("[sim.msac]\nseed = 1\n", "sim.msac: moved to robot.msac"),
        (
            "[sim.premotion]\ndistance = 1\n",
            "sim.premotion: moved to robot.premotion",
        ),
        (
            "[sim]\ncamera = \"para\"\n",
            "sim.camera: moved to robot.camera.preset",
        ),
        (
            "[sim.camera_model]\nxi = 1\n",
            "sim.camera_model: moved to robot.camera.model",
        ),
        (
            "[sim]\ncalibration = \"c.yml\"\n",
            "sim.calibration: moved to robot.camera.calibration",
        ),
        (
            "[sim]\nphi1 = \"estimated\"\n",
            "robot.phi1 = \"estimated\"",
        ),
        (
            "[robot.paper.saturation]\nv_max = 0.3\n",
            "robot.paper.saturation: moved to robot.limits",
        ),
    ];
    for (text, want) in cases {
        for e in [
            Config::from_toml(text).unwrap_err().to_string(),
            omniservo_config::RobotConfig::from_toml(text)
                .unwrap_err()
                .to_string(),
        ] {
            assert!(e.contains(want), "{text:?} -> {e}");
            assert!(e.contains("docs/configuration.md"), "{e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }
    // Configurations shipped with the repository are of the new layout.
    for file in ["robot.toml", "noise-1px.toml", "vmr-camera.toml"] {
        let path = format!("{}/../../configs/{file}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Config::from_toml(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
    }
}

/// An unset pre-motion is the measurement's (0.1 m with points, 1 m with images); a set one
/// is kept, even when it equals the points' default.
#[test]
fn the_premotion_distance_is_unset_or_what_was_written() {
    let images = |text: &str| {
        let mut c = Config::from_toml(text).unwrap();
        let points = c.servo(0.0).premotion.distance;
        c.sim.measure = omniservo_sim::Measure::Images;
        (points, c.servo(0.0).premotion.distance)
    };
    assert_eq!(images(""), (0.1, 1.0));
    assert_eq!(images("[robot.premotion]\ndistance = 0.1\n"), (0.1, 0.1));
    assert_eq!(images("[robot.premotion]\ndistance = 2.5\n"), (2.5, 2.5));
    assert_eq!(images("[robot.premotion]\nspeed = 0.2\n"), (0.1, 1.0));
}

#[test]
fn bad_values_are_named() {
    let cases = [
        ("[robot.paper]\ntau = -5\n", "robot.paper.tau"),
        ("[sim]\ndt = 0\n", "dt"),
        ("[sim]\npoints = 3\n", "points"),
        ("[sim]\nnoise_px = nan\n", "noise_px"),
        ("[robot.camera]\npreset = \"foo\"\n", "foo"),
        ("[sim]\nbogus = 1\n", "bogus"),
        ("[robot]\nbogus = 1\n", "bogus"),
        ("[robot.paper\n", "line 1"),
        ("[robot.paper]\ntau = 1e300\n", "robot.paper.tau = 1e300"),
        ("[sim]\ndt = 1e-9\n", "sim.dt = 1e-9"),
        (
            "[robot.robust]\nv_max = -0.3\n",
            "robot.robust.v_max = -0.3",
        ),
        ("[robot.robust]\nk_phi = nan\n", "robot.robust.k_phi = NaN"),
        (
            "[robot.robust]\ndrive_deg = 50.0\n",
            "robot.robust.drive_deg = 50",
        ),
        (
            "[robot.robust]\nmax_seconds = 1e300\n",
            "robot.robust.max_seconds = 1e300",
        ),
        (
            "[robot.robust.localizer]\ngain = 0\n",
            "robot.robust.localizer.gain = 0",
        ),
        (
            "[robot.robust.localizer]\ncauchy_rad = 0\n",
            "robot.robust.localizer.cauchy_rad = 0",
        ),
        (
            "[robot.robust.localizer]\nresect_period_s = -0.1\n",
            "robot.robust.localizer.resect_period_s = -0.1",
        ),
        (
            "[robot.failsafe]\narrival_view_deg = 0\n",
            "robot.failsafe.arrival_view_deg = 0",
        ),
        (
            "[robot.failsafe]\narrival_belief_m = nan\n",
            "robot.failsafe.arrival_belief_m = NaN",
        ),
        (
            "[robot.failsafe]\nhold_s = -1\n",
            "robot.failsafe.hold_s = -1",
        ),
        ("[robot.limits]\nv_max = 0\n", "robot.limits.v_max = 0"),
        (
            "[robot.premotion]\nspeed = 0\n",
            "robot.premotion.speed = 0",
        ),
        (
            "[robot.premotion]\ndistance = -1\n",
            "robot.premotion.distance = -1",
        ),
        ("[robot.msac]\nconfidence = 2\n", "robot.msac"),
        (
            "[robot.frontend.lk]\nlevels = 0\n",
            "robot.frontend.lk.levels = 0",
        ),
        (
            "[robot.frontend.lk]\naffine_levels = 5\n",
            "robot.frontend.lk.affine_levels = 5",
        ),
        (
            "[robot.frontend.corners]\nquality = 0\n",
            "robot.frontend.corners.quality = 0",
        ),
        (
            "[robot.frontend.descriptor]\nscales = []\n",
            "robot.frontend.descriptor.scales = 0",
        ),
        (
            "[robot.frontend]\nrefine_every = 0\n",
            "robot.frontend.refine_every = 0",
        ),
        (
            "[robot.frontend.matching]\nratio = nan\n",
            "robot.frontend.matching.ratio = NaN",
        ),
        (
            "[robot.camera]\nmount = { rotation = 0.0, mirrored = false }\n",
            "robot.camera.mount",
        ),
        (
            "[robot.homography]\nmin_plane_points = 3\n",
            "robot.homography.min_plane_points = 3",
        ),
        ("[sim]\nscene = \"plane\"\n", "plane"),
        (
            "[sim]\nscene = \"wall\"\nmeasure = \"images\"\n",
            "sim.scene = wall",
        ),
    ];
    for (text, name) in cases {
        let e = Config::from_toml(text).unwrap_err().to_string();
        assert!(e.contains(name), "{text:?} -> {e}");
        assert!(!e.contains('\n'), "{e}");
    }
}

#[test]
fn custom_camera_is_validated() {
    let e = Config::from_toml(
        "[robot.camera.model]\nxi = 0.9\ngamma_u = -1\ngamma_v = 230\nu0 = 512\nv0 = 384\n\
         width = 1024\nheight = 768\nmin_elevation = -0.4\nmax_elevation = 1.0\n",
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ConfigError::Robot(omniservo_config::RobotConfigError::Value {
                name: "camera.model",
                ..
            })
        ),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Config::from_toml(&text);
    }

    #[test]
    fn arbitrary_values_in_known_keys_never_panic(key in prop::sample::select(vec!["robot.paper.tau", "robot.paper.threshold", "robot.paper.boundary_layer", "sim.dt", "sim.points", "sim.noise_px", "sim.seed", "robot.paper.k_omega", "robot.premotion.speed", "robot.robust.v_max", "robot.robust.k_alpha", "robot.robust.drive_deg", "robot.robust.max_seconds", "robot.robust.localizer.gain", "robot.robust.localizer.cauchy_rad", "robot.robust.localizer.resect_period_s", "robot.limits.v_max", "robot.failsafe.hold_s", "robot.frontend.refine_gate", "robot.frontend.lk.epsilon", "robot.frontend.corners.max_corners"]), value in prop_oneof![any::<f64>().prop_map(|x| x.to_string()), any::<i64>().prop_map(|x| x.to_string()), Just("inf".to_string()), Just("-inf".to_string()), Just("nan".to_string())]) {
        let (table, field) = key.rsplit_once('.').unwrap();
        let text = format!("[{table}]\n{field} = {value}\n");
        if let Ok(c) = Config::from_toml(&text) {
            prop_assert!(c.validate().is_ok());
        }
    }
}

/// The TOML block of docs/configuration.md, the defaults as users read them.
fn documented_defaults() -> &'static str {
    let doc = include_str!("../../../docs/configuration.md");
    let start = doc
        .find("```toml\n")
        .expect("docs/configuration.md has a TOML block")
        + 8;
    let end = start + doc[start..].find("```").unwrap();
    &doc[start..end]
}

#[test]
fn the_documented_defaults_are_the_default_config() {
    assert_eq!(
        Config::from_toml(documented_defaults()).unwrap(),
        Config::default()
    );
}

/// Every key the default configuration serializes is written in the documented block: a new
/// parameter cannot be left out of docs/configuration.md (as `mismatches` once was).
#[test]
fn the_documented_defaults_name_every_parameter() {
    fn keys(prefix: &str, v: &toml::Value, out: &mut Vec<String>) {
        if let toml::Value::Table(t) = v {
            for (k, v) in t {
                let path = format!("{prefix}{k}");
                match v {
                    // Inline tables (the stop rule) and arrays are one value.
                    toml::Value::Table(_) if path != "robot.paper.stop" => {
                        keys(&format!("{path}."), v, out)
                    }
                    _ => out.push(path),
                }
            }
        }
    }
    let mut want = Vec::new();
    keys(
        "",
        &toml::Value::try_from(Config::default()).unwrap(),
        &mut want,
    );
    let mut have = Vec::new();
    let documented: toml::Table = toml::from_str(documented_defaults()).unwrap();
    keys("", &toml::Value::Table(documented), &mut have);
    let missing: Vec<&String> = want.iter().filter(|k| !have.contains(k)).collect();
    assert!(
        missing.is_empty(),
        "not in docs/configuration.md: {missing:?}"
    );
    assert!(want.len() > 60, "{want:?}");
}
