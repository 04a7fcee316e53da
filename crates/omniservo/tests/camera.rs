//! Camera models: round trips over grids, field of view, image axes, pixel bearings.

use nalgebra::{Point2, Vector3};
use omniservo::camera::ImageAxes;
use omniservo::{Bearing, CameraModel, CameraPreset, UnifiedCamera};

/// Every model under test: the presets and a rotated, mirrored, anisotropic variant.
fn models() -> Vec<(String, UnifiedCamera)> {
    let mut v: Vec<(String, UnifiedCamera)> = CameraPreset::ALL
        .iter()
        .map(|p| (p.name().to_string(), p.camera()))
        .collect();
    let mut odd = CameraPreset::Hyper.camera();
    odd.gamma_v = 240.0;
    odd.u0 = 520.3;
    odd.axes = ImageAxes {
        rotation: 0.7,
        mirrored: true,
    };
    v.push(("hyper-rotated-mirrored".into(), odd));
    let mut distorted = CameraPreset::Para.camera();
    distorted.distortion = omniservo::camera::Distortion {
        k1: 0.08,
        k2: 0.04,
        p1: 0.001,
        p2: -0.002,
    };
    v.push(("para-distorted".into(), distorted));
    v
}

/// Directions on a grid of azimuths and elevations inside the model's field of view.
fn grid(cam: &UnifiedCamera) -> Vec<Vector3<f64>> {
    let mut out = Vec::new();
    for i in 0..36 {
        let az = i as f64 * 10f64.to_radians();
        for j in 1..20 {
            let f = j as f64 / 20.0;
            let el = cam.min_elevation + f * (cam.max_elevation - cam.min_elevation);
            let r = 2.0 + j as f64;
            out.push(Vector3::new(
                r * el.cos() * az.sin(),
                r * el.cos() * az.cos(),
                r * el.sin(),
            ));
        }
    }
    out
}

#[test]
fn project_then_unproject_returns_the_ray() {
    for (name, cam) in models() {
        let mut n = 0;
        for p in grid(&cam) {
            let Some(px) = cam.project(&p) else { continue };
            n += 1;
            let ray = cam.unproject(&px).expect("a projected pixel unprojects");
            let err = (ray.into_inner() - p.normalize()).norm();
            assert!(err < 1e-12, "{name}: {err:e} at {p:?}");
            let b = Bearing::from_pixel(&cam, &px).unwrap().radians();
            let truth = p.x.atan2(p.y);
            assert!(
                omniservo::geometry::wrap_angle(b - truth).abs() < 1e-12,
                "{name}"
            );
        }
        assert!(n > 400, "{name}: only {n} grid points visible");
    }
}

#[test]
fn unproject_then_project_returns_the_pixel() {
    for (name, cam) in models() {
        let mut n = 0;
        for u in (0..cam.width).step_by(16) {
            for v in (0..cam.height).step_by(16) {
                let px = Point2::new(u as f64 + 0.25, v as f64 + 0.5);
                let Some(ray) = cam.unproject(&px) else {
                    continue;
                };
                n += 1;
                let back = cam.project(&ray).expect("an unprojected ray projects");
                assert!((back - px).norm() < 1e-9, "{name}: {px:?} -> {back:?}");
            }
        }
        assert!(n > 500, "{name}: only {n} valid pixels");
    }
}

#[test]
fn points_outside_the_mirror_or_the_image_are_not_seen() {
    let cam = CameraPreset::Hyper.camera();
    let below = Vector3::new(0.0, 1.0, -(30f64.to_radians().tan()));
    let above = Vector3::new(0.0, 1.0, 70f64.to_radians().tan());
    assert!(cam.project(&below).is_none());
    assert!(cam.project(&above).is_none());
    assert!(cam.project(&Vector3::zeros()).is_none());
    assert!(cam.unproject(&Point2::new(f64::NAN, 3.0)).is_none());
    // The image centre looks straight up, outside the hyperbolic mirror's band.
    assert!(cam.unproject(&Point2::new(512.0, 384.0)).is_none());
}

/// The field-of-view test on sines (no trigonometry per point) is the test on elevations:
/// a ray just inside the band by 1e-9 rad projects, one just outside does not, for every
/// model and azimuth, also through a projector built once.
#[test]
fn the_band_edges_are_where_the_elevations_say() {
    for (name, cam) in models() {
        let projector = cam.projector();
        for i in 0..72 {
            let az = i as f64 * 5f64.to_radians();
            let ray = |el: f64| Vector3::new(az.sin() * el.cos(), az.cos() * el.cos(), el.sin());
            let edges = [(cam.min_elevation, 1.0), (cam.max_elevation, -1.0)];
            // Past a pole (the fisheye's zenith) is the band again, not outside it.
            for (edge, inward) in edges.into_iter().filter(|(e, _)| e.abs() < 1.5) {
                let inside = ray(edge + inward * 1e-9);
                let outside = ray(edge - inward * 1e-9);
                let el = UnifiedCamera::elevation(&inside);
                assert!(el >= cam.min_elevation && el <= cam.max_elevation);
                // Inside the band it may still fall off the image: then both must agree.
                assert_eq!(
                    cam.project(&inside).is_some(),
                    projector.project(&inside).is_some(),
                    "{name}"
                );
                assert!(
                    cam.project(&outside).is_none(),
                    "{name} az {az} edge {edge}"
                );
                assert!(projector.project(&outside).is_none(), "{name}");
            }
        }
    }
}

/// A band reaching past a pole accepts every ray on that side.
#[test]
fn a_band_past_the_zenith_sees_straight_up() {
    let mut cam = CameraPreset::Fisheye.camera();
    cam.max_elevation = 2.0;
    let up = Vector3::new(1e-6, 0.0, 1.0);
    assert!(cam.projector().project(&up).is_some());
}

#[test]
fn horizon_pixel_scale_of_hyper_is_about_4_mrad() {
    // docs/method.md: with `hyper`, 1 px at the horizon is ≈ 4 mrad.
    let cam = CameraPreset::Hyper.camera();
    let p = cam.project(&Vector3::new(0.0, 1.0, 0.0)).unwrap();
    let q = Point2::new(p.x + 1.0, p.y);
    let d = Bearing::from_pixel(&cam, &q).unwrap().radians()
        - Bearing::from_pixel(&cam, &p).unwrap().radians();
    assert!((d.abs() - 0.0039).abs() < 0.0003, "{d}");
}

#[test]
fn presets_have_documented_parameters() {
    let h = CameraPreset::Hyper.camera();
    assert_eq!(
        (h.xi, h.gamma_u, h.width, h.height),
        (0.9, 230.0, 1024, 768)
    );
    let p = CameraPreset::Para.camera();
    assert_eq!((p.xi, p.gamma_u), (1.0, 170.0));
    let f = CameraPreset::Fisheye.camera();
    assert_eq!((f.xi, f.gamma_u), (1.8, 500.0));
    assert!((f.max_elevation.to_degrees() - 90.0).abs() < 1e-12);
    for c in CameraPreset::ALL {
        assert_eq!(CameraPreset::from_name(c.name()), Some(c));
        assert!(c.camera().validate().is_ok());
    }
}
