//! Wide-baseline matching between the initial and target images of the Table 1 starts (5 to
//! 14 m apart), scored against the renderer's exact image motion: enough correct matches,
//! most of them sharpened to a fraction of a pixel, and the two-view check keeps the planar
//! rotation between the images.

use nalgebra::Point2;
use omniservo::{CameraModel, CameraPreset, Pose2};
use omniservo_vision::frontend::{Frontend, FrontendParams};
use omniservo_vision::{RenderedScene, Renderer, Room3};

fn renderer() -> Renderer {
    let mut r = Renderer::new(RenderedScene {
        room: Room3::default(),
        camera: CameraPreset::Hyper.camera().into(),
        camera_height: 1.0,
    });
    r.samples = 2;
    r
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn table1_initial_and_target_images_match() {
    let r = renderer();
    let cam = r.scene.camera.clone();
    let target = r.render(&Pose2::ORIGIN);
    // (start, matches at least, correct within 2 px at least)
    for ((x, y, phi), least, correct) in [
        ((5.0, -5.0, 45.0), 50, 45),
        ((-5.0, -12.0, -30.0), 30, 20),
        ((0.0, -8.0, 0.0), 50, 45),
        ((1.0, -14.0, -6.0), 20, 12),
    ] {
        let start = Pose2::from_degrees(x, y, phi);
        let f = Frontend::new(&target, &r.render(&start), &cam, FrontendParams::default()).unwrap();
        let (initial, matched) = f.matched_pixels();
        let errors: Vec<f64> = initial
            .iter()
            .zip(&matched)
            .map(|(a, b)| {
                r.motion(&start, &Pose2::ORIGIN, a)
                    .map_or(f64::INFINITY, |t| (t - b).norm())
            })
            .collect();
        let good: Vec<f64> = errors.iter().copied().filter(|e| *e < 2.0).collect();
        let m = median(good.clone());
        eprintln!(
            "({x}, {y}, {phi}°): {} matches, {} within 2 px (median {m:.2} px)",
            errors.len(),
            good.len()
        );
        assert!(errors.len() >= least, "{} matches", errors.len());
        assert!(good.len() >= correct, "{} correct", good.len());
        assert!(m < 0.5, "median error of the correct ones {m:.2} px");
    }
}

#[test]
fn the_two_view_check_recovers_the_turn_between_the_images() {
    // Rays of the exact motion of a grid, with a tenth of them replaced by wrong partners.
    let r = renderer();
    let cam = r.scene.camera.clone();
    let start = Pose2::from_degrees(5.0, -5.0, 45.0);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for u in (100..900).step_by(37) {
        for v in (100..700).step_by(41) {
            let p = Point2::new(f64::from(u), f64::from(v));
            if let (Some(q), Some(ra)) = (r.motion(&start, &Pose2::ORIGIN, &p), cam.unproject(&p)) {
                a.push(ra.into_inner());
                b.push(cam.unproject(&q).unwrap().into_inner());
            }
        }
    }
    let n = a.len();
    let mut wrong = vec![false; n];
    for k in (0..n).step_by(10) {
        b.swap(k, (k + n / 2) % n);
        wrong[k] = true;
        wrong[(k + n / 2) % n] = true;
    }
    let g = omniservo_vision::features::planar_motion(&a, &b, 0.005).unwrap();
    let turn = g.psi.to_degrees();
    eprintln!("{n} pairs, ψ = {turn:.2}°");
    // Rays turn by the start's heading between the two robot frames (45°, either sign
    // convention within a quarter degree of the search step).
    assert!(
        (turn.rem_euclid(360.0) - 45.0).abs() < 0.5 || (turn.rem_euclid(360.0) - 315.0).abs() < 0.5,
        "{turn}"
    );
    let right_kept = (0..n).filter(|&i| !wrong[i] && g.inliers[i]).count();
    let wrong_kept = (0..n).filter(|&i| wrong[i] && g.inliers[i]).count();
    let n_wrong = wrong.iter().filter(|w| **w).count();
    assert_eq!(right_kept, n - n_wrong, "exact matches dropped");
    // A wrong partner passes only when it happens to lie on the epipolar curve.
    assert!(
        wrong_kept * 5 <= n_wrong,
        "{wrong_kept} of {n_wrong} wrong ones kept"
    );
}
