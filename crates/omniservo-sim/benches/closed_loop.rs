//! One whole closed-loop run (pre-motion, τ = 100 s of step 1, 20 s of step 2 at 100 Hz,
//! tensor estimated from 30 simulated points every period), and one control period.

use divan::black_box;
use omniservo::Pose2;
use omniservo_sim::{run, Config};

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 10)]
fn closed_loop_run_100hz() -> f64 {
    let c = Config::default();
    run(black_box(&c), Pose2::from_degrees(-5.0, -12.0, -30.0)).position_error()
}

#[divan::bench(sample_count = 10)]
fn closed_loop_run_10hz() -> f64 {
    let mut c = Config::default();
    c.sim.dt = 0.1;
    run(black_box(&c), Pose2::from_degrees(-5.0, -12.0, -30.0)).position_error()
}

/// The robust law as `sweep --law robust --dt 0.05` runs it: MSAC until the localizer
/// starts, then the resection every other period, the three-view refinement and the bundle
/// adjustment now and then.
#[divan::bench(sample_count = 10)]
fn robust_law_run_20hz() -> f64 {
    let mut c = Config::default();
    c.sim.dt = 0.05;
    c.robot.law = omniservo_sim::LawKind::Robust;
    c.robot.estimator = omniservo::Estimator::Msac;
    run(black_box(&c), Pose2::from_degrees(-5.0, -12.0, -30.0)).position_error()
}

/// What the simulated camera costs per period: 30 scene points projected, with 0 or 1 px
/// of noise, and back to bearings through the camera model (the floor under any sweep),
/// its projectors and buffers kept as the closed loop keeps them.
#[divan::bench(args = [0.0, 1.0])]
fn measure_30_points(bencher: divan::Bencher, noise_px: f64) {
    use rand::SeedableRng;
    let c = Config::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let scene = omniservo_sim::Scene::on_walls(&c.sim.room, 30, &mut rng);
    let model = omniservo_sim::MeasurementModel {
        camera: c.camera(),
        extraction: c.camera(),
        dropout: 0.0,
        camera_height: c.sim.camera_height,
        noise_px,
        noise_memory: 0.0,
    };
    let pose = Pose2::from_degrees(-2.0, -6.0, -20.0);
    let (mut eye, mut view) = (model.eye(), model.observe(&pose, &scene, &mut rng));
    bencher.bench_local(|| {
        model.observe_into(&mut eye, black_box(&pose), &scene, &mut rng, &mut view);
        view.visible()
    });
}

/// One period of `--measure images` after rendering: the current image's pyramid and the
/// tracking of the matched features (with the occasional target refinement), bearings, MSAC
/// on the tensor and the paper law — everything a robot does per camera frame. One thread.
#[divan::bench(sample_count = 40)]
fn frame_pipeline_1024x768(bencher: divan::Bencher) {
    use omniservo::control::Observation;
    use omniservo::tensor::msac_from;
    use omniservo::{Bearing, BearingTriplet, CameraPreset, Controller, LawParams, RobustParams};
    use omniservo_vision::frontend::{Frontend, FrontendParams};
    use omniservo_vision::{RenderedScene, Renderer, Room3};
    let camera: omniservo::Camera = CameraPreset::Hyper.camera().into();
    let mut renderer = Renderer::new(RenderedScene {
        room: Room3::default(),
        camera: camera.clone(),
        camera_height: 1.0,
    });
    renderer.samples = 2;
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let frames = [
        renderer.render(&Pose2::from_degrees(0.0, -7.0, 1.0)),
        renderer.render(&Pose2::from_degrees(0.0, -6.99, 1.1)),
    ];
    let mut frontend = Frontend::new(
        &renderer.render(&Pose2::ORIGIN),
        &renderer.render(&start),
        &camera,
        FrontendParams::default(),
    )
    .unwrap();
    let _ = frontend.push(&frames[0]);
    let mut law = omniservo::TwoStepLaw::new(LawParams::default());
    let mut k = 0usize;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = |p: &nalgebra::Point2<f64>| Bearing::from_pixel(&camera, p);
    let mut begun = false;
    let mut previous = None;
    bencher.bench_local(|| {
        pool.install(|| {
            k += 1;
            let found = frontend.push(&frames[k % 2]).unwrap();
            let trip: Vec<BearingTriplet> = found
                .iter()
                .filter_map(|c| {
                    Some(BearingTriplet::new(
                        b(&c.initial)?,
                        b(&c.current)?,
                        b(&c.target)?,
                    ))
                })
                .collect();
            // Warm-started from the last estimate, as the loop does.
            let est = msac_from(&trip, &RobustParams::default(), previous.as_ref()).unwrap();
            previous = Some(est.estimate.tensor);
            let t = est.estimate.tensor.normalized().unwrap();
            let obs = Observation::tensor_only(t);
            if !begun {
                law.begin(&obs).unwrap();
                begun = true;
            }
            black_box(law.update(1.0 + k as f64 * 0.1, &obs).map(|o| o.command))
        })
    });
}
