//! The renderer: deterministic, lit only inside the mirror, and its ground-truth motion is
//! consistent with the camera model, with rotation, and with the pictures themselves.

use nalgebra::Point2;
use omniservo::{Camera, CameraModel, CameraPreset, KannalaBrandtCamera, Pose2};
use omniservo_vision::{RenderedScene, Renderer, Room3};

fn renderer(camera: impl Into<Camera>) -> Renderer {
    let mut r = Renderer::new(RenderedScene {
        room: Room3::default(),
        camera: camera.into(),
        camera_height: 1.0,
    });
    r.samples = 2;
    r
}

/// Basalt's calibration of a RealSense T265 fisheye (`../shared/data/calibrations/basalt/
/// t265_kb4_calib.json`, camera 0): a model the calibration tools write, not one of ours.
fn t265() -> Camera {
    KannalaBrandtCamera {
        fx: 286.60144163375526,
        fy: 286.4617087423328,
        cx: 422.2765876951761,
        cy: 395.2246466040553,
        k: [
            -0.006762412326815424,
            0.045170283325720005,
            -0.043515167278210636,
            0.008374959821591333,
        ],
        width: 848,
        height: 800,
    }
    .into()
}

/// The presets and the fisheye.
fn cameras() -> Vec<Camera> {
    let mut all: Vec<Camera> = CameraPreset::ALL
        .iter()
        .map(|p| p.camera().into())
        .collect();
    all.push(t265());
    all
}

/// Pixels on a grid inside the valid region.
fn grid(r: &Renderer) -> Vec<Point2<f64>> {
    let c = &r.scene.camera;
    let (width, height) = c.size();
    let mut v = Vec::new();
    for u in (8..width - 8).step_by(23) {
        for w in (8..height - 8).step_by(23) {
            let p = Point2::new(f64::from(u) + 0.3, f64::from(w) + 0.7);
            if c.unproject(&p).is_some() {
                v.push(p);
            }
        }
    }
    v
}

#[test]
fn rendering_is_deterministic_and_lit_only_inside_the_mirror() {
    for camera in cameras() {
        let preset = camera.model();
        let r = renderer(camera);
        let pose = Pose2::from_degrees(1.0, -6.0, 20.0);
        let (a, b) = (r.render(&pose), r.render(&pose));
        assert_eq!(a, b, "{preset:?}");
        let cam = &r.scene.camera;
        let (mut lit, mut dark_inside) = (0, 0);
        for (u, v, px) in a.enumerate_pixels() {
            let p = Point2::new(f64::from(u), f64::from(v));
            // Pixels whose whole footprint is outside the mirror stay black.
            let corners = [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)];
            let outside = corners
                .iter()
                .all(|(du, dv)| cam.unproject(&Point2::new(p.x + du, p.y + dv)).is_none());
            if outside {
                assert_eq!(
                    px.0[0], 0,
                    "{preset:?}: lit pixel ({u}, {v}) outside the mirror"
                );
            } else if cam.unproject(&p).is_some() {
                lit += 1;
                dark_inside += usize::from(px.0[0] == 0);
            }
        }
        assert!(lit > 100_000, "{preset:?}: {lit}");
        assert_eq!(dark_inside, 0, "{preset:?}: texture is never black");
    }
}

#[test]
fn motion_round_trips_and_is_the_identity_without_motion() {
    let r = renderer(CameraPreset::Hyper.camera());
    let (a, b) = (
        Pose2::from_degrees(1.0, -6.0, 20.0),
        Pose2::from_degrees(1.3, -5.6, 24.0),
    );
    let mut n = 0;
    for p in grid(&r) {
        assert!((r.motion(&a, &a, &p).unwrap() - p).norm() < 1e-9);
        let Some(q) = r.motion(&a, &b, &p) else {
            continue;
        };
        let Some(back) = r.motion(&b, &a, &q) else {
            continue;
        };
        assert!((back - p).norm() < 1e-6, "{p:?} → {q:?} → {back:?}");
        n += 1;
    }
    assert!(n > 500, "{n}");
}

#[test]
fn turning_in_place_rotates_the_image_about_its_centre() {
    // Identity image axes: a turn by +δ (counter-clockwise) moves every bearing by +δ, i.e.
    // rotates the image about the principal point by −δ in (u, v) (u right, v forward/down).
    let r = renderer(CameraPreset::Hyper.camera());
    let a = Pose2::from_degrees(1.0, -6.0, 20.0);
    let delta = 3f64.to_radians();
    let b = Pose2::new(a.x, a.y, a.phi + delta);
    let c = r.scene.camera.principal_point();
    for p in grid(&r) {
        let Some(q) = r.motion(&a, &b, &p) else {
            continue;
        };
        let (du, dv) = (p.x - c.x, p.y - c.y);
        // θ = atan2(du, dv) grows by δ: (du, dv) rotates by δ in the (v, u) sense.
        let expected = Point2::new(
            c.x + du * delta.cos() + dv * delta.sin(),
            c.y - du * delta.sin() + dv * delta.cos(),
        );
        assert!((q - expected).norm() < 1e-6, "{p:?}: {q:?} vs {expected:?}");
    }
}

#[test]
fn pictures_agree_with_the_ground_truth_motion() {
    // The texture seen at p from A is the texture seen at motion(p) from B (sampled without
    // antialiasing, so that a pixel is exactly one ray).
    for camera in [CameraPreset::Hyper.camera().into(), t265()] {
        let mut r = renderer(camera);
        r.samples = 1;
        let (a, b) = (
            Pose2::from_degrees(1.0, -6.0, 20.0),
            Pose2::from_degrees(1.2, -5.7, 22.0),
        );
        let (mut same, mut n) = (0, 0);
        for p in grid(&r) {
            let (Some(q), Some(ha)) = (r.motion(&a, &b, &p), r.hit(&a, &p)) else {
                continue;
            };
            let hb = r.hit(&b, &q).unwrap();
            n += 1;
            same += usize::from(ha.surface == hb.surface && (ha.point - hb.point).norm() < 1e-6);
        }
        assert!(
            n > 500 && same == n,
            "{}: {same}/{n}",
            r.scene.camera.model()
        );
    }
}
