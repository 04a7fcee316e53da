//! Rendering one 1024×768 frame (3×3 rays per pixel), both cores; tracking, one thread.

use omniservo::{CameraPreset, Pose2};
use omniservo_vision::{RenderedScene, Renderer, Room3};

fn main() {
    divan::main();
}

/// The reference room through the hyperbolic mirror, the camera 1 m above the floor.
fn room_renderer() -> Renderer {
    Renderer::new(RenderedScene {
        room: Room3::default(),
        camera: CameraPreset::Hyper.camera().into(),
        camera_height: 1.0,
    })
}

#[divan::bench(sample_count = 10)]
fn render_1024x768_hyper(bencher: divan::Bencher) {
    let r = room_renderer();
    bencher.bench(|| r.render(divan::black_box(&Pose2::from_degrees(5.0, -5.0, 45.0))));
}

/// The same frame at 2×2 rays across edges: what `--measure images` renders each period
/// (`sim.render_samples = 2`).
#[divan::bench(sample_count = 10)]
fn render_1024x768_hyper_2x2(bencher: divan::Bencher) {
    let mut r = room_renderer();
    r.samples = 2;
    bencher.bench(|| r.render(divan::black_box(&Pose2::from_degrees(5.0, -5.0, 45.0))));
}

/// Tracking 100 corners between two 1024×768 frames (pyramids built once), one thread.
#[divan::bench(sample_count = 20)]
fn track_100_corners(bencher: divan::Bencher) {
    use omniservo::CameraModel;
    use omniservo_vision::track::{shi_tomasi, track, CornerParams, LkParams, Pyramid};
    let r = room_renderer();
    let (a, b) = (
        Pose2::from_degrees(1.0, -6.0, 20.0),
        Pose2::from_degrees(0.9, -5.8, 21.5),
    );
    let p = LkParams::default();
    let (pa, pb) = (
        Pyramid::new(&r.render(&a), p.levels),
        Pyramid::new(&r.render(&b), p.levels),
    );
    let cam = r.scene.camera;
    let valid = |x: f64, y: f64| cam.unproject(&nalgebra::Point2::new(x, y)).is_some();
    let pts = shi_tomasi(&pa.levels[0], &CornerParams::default(), valid);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    bencher.bench(|| pool.install(|| track(&pa, &pb, divan::black_box(&pts), &p)));
}

/// Keyframe tracking of ~100 corners while the robot turns in place 1.5° per frame (the
/// image rotates about its centre, so warped windows at every level): one frame's pyramid
/// and tracking, the work per frame pair of `omniservo track`, one thread.
#[divan::bench(sample_count = 20)]
fn sequence_turn_per_frame(bencher: divan::Bencher) {
    use omniservo::CameraModel;
    use omniservo_vision::track::{CornerParams, LkParams, SequenceTracker};
    const FRAMES: usize = 8;
    let r = room_renderer();
    let pose = |k: usize| Pose2::from_degrees(1.0, -6.0, 20.0 + 1.5 * k as f64);
    let first = r.render(&pose(0));
    let frames: Vec<_> = (1..=FRAMES).map(|k| r.render(&pose(k))).collect();
    let cam = r.scene.camera;
    let valid = |x: f64, y: f64| cam.unproject(&nalgebra::Point2::new(x, y)).is_some();
    let start =
        SequenceTracker::from_corners(&first, &CornerParams::default(), LkParams::default(), valid);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    bencher
        .counter(divan::counter::ItemsCount::new(FRAMES))
        .with_inputs(|| start.clone())
        .bench_local_values(|mut t| {
            pool.install(|| {
                for f in &frames {
                    divan::black_box(t.push(f));
                }
            })
        });
}

/// The three-level pyramid of one 1024×768 frame (each tracked frame builds one), one thread.
#[divan::bench(sample_count = 40)]
fn pyramid_1024x768(bencher: divan::Bencher) {
    use omniservo_vision::track::Pyramid;
    let r = room_renderer();
    let img = r.render(&Pose2::from_degrees(1.0, -6.0, 20.0));
    bencher.bench(|| Pyramid::new(divan::black_box(&img), 3));
}
