//! The tracker against the renderer's exact image motion: sub-0.1 px on translation, and no
//! drift when the robot turns in place (where a shift-only window drifts).

use nalgebra::Point2;
use omniservo::{CameraModel, CameraPreset, Pose2};
use omniservo_vision::track::{
    shi_tomasi, track, CornerParams, Image32, LkParams, Pyramid, TrackStatus,
};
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

/// Tracks corners of the first frame through the sequence; returns, per frame, the errors of
/// the points still tracked against the exact motion from the first frame.
fn run(poses: &[Pose2], params: &LkParams) -> Vec<Vec<f64>> {
    let r = renderer();
    let cam = r.scene.camera.clone();
    let frames: Vec<Pyramid> = poses
        .iter()
        .map(|p| Pyramid::new(&r.render(p), params.levels))
        .collect();
    let valid = |x: f64, y: f64| {
        [
            (-16.0, -16.0),
            (16.0, -16.0),
            (-16.0, 16.0),
            (16.0, 16.0),
            (0.0, 0.0),
        ]
        .iter()
        .all(|(dx, dy)| cam.unproject(&Point2::new(x + dx, y + dy)).is_some())
    };
    let img0: &Image32 = &frames[0].levels[0];
    let start = shi_tomasi(img0, &CornerParams::default(), valid);
    assert!(start.len() >= 80, "{} corners", start.len());
    let mut pts: Vec<Option<Point2<f64>>> = start.iter().map(|p| Some(*p)).collect();
    let mut errors = Vec::new();
    for k in 1..poses.len() {
        let alive: Vec<(usize, Point2<f64>)> = pts
            .iter()
            .enumerate()
            .filter_map(|(i, p)| Some((i, (*p)?)))
            .collect();
        let tracks = track(
            &frames[k - 1],
            &frames[k],
            &alive.iter().map(|a| a.1).collect::<Vec<_>>(),
            params,
        );
        let mut e = Vec::new();
        let step = start
            .iter()
            .filter_map(|p| {
                Some(
                    (r.motion(&poses[0], &poses[k], p)? - r.motion(&poses[0], &poses[k - 1], p)?)
                        .norm(),
                )
            })
            .fold(0.0, f64::max);
        eprintln!("frame {k}: largest true motion {step:.1} px");
        for ((i, _), t) in alive.iter().zip(&tracks) {
            if t.status != TrackStatus::Tracked {
                pts[*i] = None;
                continue;
            }
            pts[*i] = Some(t.position);
            if let Some(truth) = r.motion(&poses[0], &poses[k], &start[*i]) {
                e.push((t.position - truth).norm());
            }
        }
        errors.push(e);
    }
    errors
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn tracks_forward_motion_to_a_tenth_of_a_pixel() {
    // Steps of 0.25 m and 2°: near floor points move up to ~20 px per frame.
    let poses: Vec<Pose2> = (0..5)
        .map(|k| {
            Pose2::from_degrees(
                1.0 - 0.15 * k as f64,
                -6.0 + 0.2 * k as f64,
                20.0 + 2.0 * k as f64,
            )
        })
        .collect();
    let errors = run(&poses, &LkParams::default());
    for (k, e) in errors.iter().enumerate() {
        assert!(e.len() >= 60, "frame {}: {} tracked", k + 1, e.len());
        let m = median(e);
        eprintln!(
            "frame {}: {} tracked, median error {m:.4} px",
            k + 1,
            e.len()
        );
        assert!(m <= 0.1, "frame {}: median error {m:.3} px", k + 1);
    }
}

#[test]
fn turning_in_place_does_not_drift() {
    // 30° in steps of 1.5°, all of step 2 in miniature.
    let poses: Vec<Pose2> = (0..=20)
        .map(|k| Pose2::from_degrees(1.0, -6.0, 20.0 + 1.5 * k as f64))
        .collect();
    let affine = run(&poses, &LkParams::default());
    let shift_only = run(
        &poses,
        &LkParams {
            affine_levels: 0,
            ..LkParams::default()
        },
    );
    let (a, s) = (
        median(affine.last().unwrap()),
        median(shift_only.last().unwrap()),
    );
    eprintln!("after 30°: affine median error {a:.4} px, shift-only {s:.4} px");
    assert!(a <= 0.1, "affine tracker drifted {a:.3} px");
    assert!(
        s > 2.0 * a,
        "the rotation test does not exercise the warp: {s:.3} vs {a:.3}"
    );
}

#[test]
fn long_slow_sequences_do_not_drift() {
    // 60 frames of 2 cm and 0.2° each, as the loop sees at 10 Hz: the keyframe tracker stays
    // near the truth where chaining frame to frame accumulates. Iterated to full convergence
    // (ε = 1e-4) the tracker ends 0.10–0.11 px from the truth after these 1.2 m and 12°
    // (windows straddling depth edges do not move as their centre point does), chained 0.71.
    use omniservo_vision::track::SequenceTracker;
    let poses: Vec<Pose2> = (0..=60)
        .map(|k| Pose2::from_degrees(0.5, -7.0 + 0.02 * k as f64, 10.0 + 0.2 * k as f64))
        .collect();
    let r = renderer();
    let cam = r.scene.camera.clone();
    let frames: Vec<_> = poses.iter().map(|p| r.render(p)).collect();
    let valid = omniservo_vision::frontend::window_inside(&cam, 16.0);
    let mut tracker = SequenceTracker::from_corners(
        &frames[0],
        &CornerParams::default(),
        LkParams::default(),
        valid,
    );
    let start: Vec<Point2<f64>> = tracker.current.iter().flatten().copied().collect();
    for f in &frames[1..] {
        tracker.push(f);
    }
    // Distances from the true positions in the last frame of the features still tracked.
    let errors = |now: &[Option<Point2<f64>>]| -> Vec<f64> {
        (start.iter().zip(now))
            .filter_map(|(p0, p)| Some((r.motion(&poses[0], &poses[60], p0)? - (*p)?).norm()))
            .collect()
    };
    let e = errors(&tracker.current);
    let m = median(&e);
    eprintln!(
        "after 60 frames: {} tracked, median error {m:.4} px",
        e.len()
    );
    assert!(e.len() >= 70, "{} tracked", e.len());
    // The same features chained frame to frame, for comparison.
    let pyr: Vec<Pyramid> = frames.iter().map(|f| Pyramid::new(f, 3)).collect();
    let mut pts: Vec<Option<Point2<f64>>> = start.iter().map(|p| Some(*p)).collect();
    for k in 1..frames.len() {
        let alive: Vec<usize> = (0..pts.len()).filter(|&i| pts[i].is_some()).collect();
        let from: Vec<Point2<f64>> = alive.iter().filter_map(|&i| pts[i]).collect();
        let t = track(&pyr[k - 1], &pyr[k], &from, &LkParams::default());
        for (&i, t) in alive.iter().zip(&t) {
            pts[i] = (t.status == TrackStatus::Tracked).then_some(t.position);
        }
    }
    let chained = errors(&pts);
    let mc = median(&chained);
    eprintln!(
        "chained: {} tracked, median error {mc:.4} px",
        chained.len()
    );
    assert!(m <= 0.15, "median error {m:.3} px after 60 frames");
    assert!(m < mc / 4.0, "keyframes {m:.3} px, chained {mc:.3} px");
}
