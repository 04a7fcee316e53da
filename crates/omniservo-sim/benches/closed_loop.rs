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

/// The robust law as `sweep --law robust --dt 0.05` runs it: MSAC every period, the
/// three-view refinement and the resection.
#[divan::bench(sample_count = 10)]
fn robust_law_run_20hz() -> f64 {
    let mut c = Config::default();
    c.sim.dt = 0.05;
    c.sim.controller = omniservo_sim::LawKind::Robust;
    c.sim.estimator = omniservo::Estimator::Msac;
    run(black_box(&c), Pose2::from_degrees(-5.0, -12.0, -30.0)).position_error()
}
