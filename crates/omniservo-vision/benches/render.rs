//! Rendering one 1024×768 frame (3×3 rays per pixel), both cores.

use omniservo::{CameraPreset, Pose2};
use omniservo_vision::{RenderedScene, Renderer, Room3};

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 10)]
fn render_1024x768_hyper(bencher: divan::Bencher) {
    let r = Renderer::new(RenderedScene {
        room: Room3::default(),
        camera: CameraPreset::Hyper.camera(),
        camera_height: 1.0,
    });
    bencher.bench(|| r.render(divan::black_box(&Pose2::from_degrees(5.0, -5.0, 45.0))));
}

/// Tracking 100 corners between two 1024×768 frames (pyramids built once), one thread.
#[divan::bench(sample_count = 20)]
fn track_100_corners(bencher: divan::Bencher) {
    use omniservo::CameraModel;
    use omniservo_vision::track::{shi_tomasi, track, CornerParams, LkParams, Pyramid};
    let r = Renderer::new(RenderedScene {
        room: Room3::default(),
        camera: CameraPreset::Hyper.camera(),
        camera_height: 1.0,
    });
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
