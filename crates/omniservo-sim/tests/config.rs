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
        "[law]\ntau = 60\nstop = { rule = \"t122_below\", threshold = 0.001, seconds = 30 }\n\
         [law.saturation]\nv_max = 0.3\n[sim]\nnoise_px = 1.0\ncamera = \"para\"\n[sim.premotion]\ndistance = 1.0\n",
    )
    .unwrap();
    assert_eq!(c.law.tau, 60.0);
    assert_eq!(c.law.saturation.v_max, Some(0.3));
    assert_eq!(c.sim.noise_px, 1.0);
    assert_eq!(c.sim.camera, omniservo::CameraPreset::Para);
    assert_eq!(c.sim.premotion.distance, Some(1.0));
    assert_eq!(c.law.k1, Config::default().law.k1);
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
    assert_eq!(images("[sim.premotion]\ndistance = 0.1\n"), (0.1, 0.1));
    assert_eq!(images("[sim.premotion]\ndistance = 2.5\n"), (2.5, 2.5));
    assert_eq!(images("[sim.premotion]\nspeed = 0.2\n"), (0.1, 1.0));
}

#[test]
fn bad_values_are_named() {
    let cases = [
        ("[law]\ntau = -5\n", "tau"),
        ("[sim]\ndt = 0\n", "dt"),
        ("[sim]\npoints = 3\n", "points"),
        ("[sim]\nnoise_px = nan\n", "noise_px"),
        ("[sim]\ncamera = \"foo\"\n", "foo"),
        ("[sim]\nbogus = 1\n", "bogus"),
        ("[law\n", "line 1"),
        ("[law]\ntau = 1e300\n", "law.tau = 1e300"),
        ("[sim]\ndt = 1e-9\n", "sim.dt = 1e-9"),
        ("[robust]\nv_max = -0.3\n", "robust.v_max = -0.3"),
        ("[robust]\nk_phi = nan\n", "robust.k_phi = NaN"),
        ("[robust]\ndrive_deg = 50.0\n", "robust.drive_deg = 50"),
        (
            "[robust]\nmax_seconds = 1e300\n",
            "robust.max_seconds = 1e300",
        ),
        (
            "[robust.localizer]\ngain = 0\n",
            "robust.localizer.gain = 0",
        ),
        (
            "[robust.localizer]\ncauchy_rad = 0\n",
            "robust.localizer.cauchy_rad = 0",
        ),
        (
            "[robust.localizer]\nresect_period_s = -0.1\n",
            "robust.localizer.resect_period_s = -0.1",
        ),
        (
            "[failsafe]\narrival_view_deg = 0\n",
            "failsafe.arrival_view_deg = 0",
        ),
        (
            "[failsafe]\narrival_belief_m = nan\n",
            "failsafe.arrival_belief_m = NaN",
        ),
    ];
    for (text, name) in cases {
        let e = Config::from_toml(text).unwrap_err().to_string();
        assert!(e.contains(name), "{text:?} -> {e}");
        assert!(
            !e.contains("sim.failsafe"),
            "[failsafe] is no [sim] table: {e}"
        );
        assert!(!e.contains('\n'), "{e}");
    }
}

#[test]
fn custom_camera_is_validated() {
    let e = Config::from_toml(
        "[sim.camera_model]\nxi = 0.9\ngamma_u = -1\ngamma_v = 230\nu0 = 512\nv0 = 384\n\
         width = 1024\nheight = 768\nmin_elevation = -0.4\nmax_elevation = 1.0\n",
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ConfigError::Sim {
                name: "camera_model",
                ..
            }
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
    fn arbitrary_values_in_known_keys_never_panic(key in prop::sample::select(vec!["law.tau", "law.threshold", "law.boundary_layer", "sim.dt", "sim.points", "sim.noise_px", "sim.seed", "law.k_omega", "sim.premotion.speed", "robust.v_max", "robust.k_alpha", "robust.drive_deg", "robust.max_seconds", "robust.localizer.gain", "robust.localizer.cauchy_rad", "robust.localizer.resect_period_s"]), value in prop_oneof![any::<f64>().prop_map(|x| x.to_string()), any::<i64>().prop_map(|x| x.to_string()), Just("inf".to_string()), Just("-inf".to_string()), Just("nan".to_string())]) {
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
                    toml::Value::Table(_) if path != "law.stop" => {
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
