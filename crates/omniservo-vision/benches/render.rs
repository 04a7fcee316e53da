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
