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

/// Driven from the farthest Table 1 start to the target by way of a detour (4 m to the right,
/// turned 60°), the first match's features leave the view or hide on the way; the front end
/// finds new ones in the current images, matched to the target and initial images, so that
/// at least 20 remain at the end — and the new ones are right: their initial, current and
/// target pixels are one scene point, by the renderer's exact motion.
#[test]
fn features_lost_on_the_way_are_found_again() {
    let r = renderer();
    let cam = r.scene.camera.clone();
    let start = Pose2::from_degrees(1.0, -14.0, -6.0);
    let target = r.render(&Pose2::ORIGIN);
    let initial = r.render(&start);
    let frames = 200;
    let detour = Pose2::from_degrees(5.0, -7.0, 60.0);
    let between = |a: &Pose2, b: &Pose2, s: f64| {
        Pose2::new(
            a.x + s * (b.x - a.x),
            a.y + s * (b.y - a.y),
            a.phi + s * (b.phi - a.phi),
        )
    };
    let pose = |k: usize| {
        let s = 2.0 * k as f64 / frames as f64;
        if s <= 1.0 {
            between(&start, &detour, s)
        } else {
            between(&detour, &Pose2::ORIGIN, s - 1.0)
        }
    };
    let run = |params: FrontendParams| {
        let mut f = Frontend::new(&target, &initial, &cam, params).unwrap();
        let first = f.matched();
        let mut last = Vec::new();
        for k in 1..=frames {
            last = f.push(&r.render(&pose(k))).unwrap();
        }
        (first, last)
    };
    let without = FrontendParams {
        redetect_every: 0,
        ..FrontendParams::default()
    };
    let (first, kept) = run(without);
    let (_, found) = run(FrontendParams::default());
    eprintln!(
        "{first} matched at the start; at the end {} without the search, {} with it",
        kept.len(),
        found.len()
    );
    assert!(found.len() >= 20, "{} at the end", found.len());
    let new: Vec<_> = found.iter().filter(|c| c.id >= first).collect();
    let end = pose(frames);
    let right = new
        .iter()
        .filter(|c| {
            let to_target = |from: &Pose2, p| r.motion(from, &Pose2::ORIGIN, p);
            let near = |p: Option<Point2<f64>>| p.is_some_and(|p| (p - c.target).norm() < 2.0);
            near(to_target(&start, &c.initial)) && near(to_target(&end, &c.current))
        })
        .count();
    assert!(new.len() >= 15, "{} new features at the end", new.len());
    assert!(
        right * 10 >= new.len() * 9,
        "{right} of {} new features are one scene point in the three images",
        new.len()
    );
}

/// From 16 m away, (6, −15, −30°), 300 corners give fewer than 20 first matches; the search
/// widened to three times the corners finds more, and as large a share of them correct
/// (within 2 px of the renderer's exact image motion).
#[test]
fn a_far_start_widens_its_first_match() {
    let r = renderer();
    let cam = r.scene.camera.clone();
    let target = r.render(&Pose2::ORIGIN);
    let start = Pose2::from_degrees(6.0, -15.0, -30.0);
    let initial = r.render(&start);
    let correct = |f: &Frontend| {
        let (initial, matched) = f.matched_pixels();
        let good = initial
            .iter()
            .zip(&matched)
            .filter(|(a, b)| {
                r.motion(&start, &Pose2::ORIGIN, a)
                    .is_some_and(|t| (t - *b).norm() < 2.0)
            })
            .count();
        (initial.len(), good)
    };
    let narrow = FrontendParams {
        widen_below: 0,
        ..FrontendParams::default()
    };
    let (few, few_good) = correct(&Frontend::new(&target, &initial, &cam, narrow).unwrap());
    let wide = Frontend::new(&target, &initial, &cam, FrontendParams::default()).unwrap();
    let (many, many_good) = correct(&wide);
    eprintln!("300 corners: {few} matches ({few_good} correct); widened: {many} ({many_good})");
    assert!(
        few < 20,
        "{few} matches without widening: the start is not a far one"
    );
    assert!(
        many > few && many >= 10,
        "{many} matches widened against {few}"
    );
    assert!(
        many_good * few >= few_good * many,
        "{many_good}/{many} vs {few_good}/{few}"
    );
}
