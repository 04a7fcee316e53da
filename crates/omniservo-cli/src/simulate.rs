use crate::args::{MeasureArg, Phi1Arg, SimulateArgs, StartArg, TensorArg};
use crate::error::CliError;
use crate::output::{csv, figures, json, table};
use omniservo::control::compact;
use omniservo::{Estimator, Pose2};
use omniservo_sim::{Config, Keep, Measure, PaperCell, Phi1Mode, RunResult, TensorSource};
use rayon::prelude::*;

/// One run to do, and the paper's cell when it is one of Table 1's.
pub struct Job {
    pub start: Pose2,
    pub phi1: Phi1Mode,
    pub paper: Option<PaperCell>,
}

/// `omniservo simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let config = build_config(args)?;
    let jobs = jobs(args, &config)?;
    // The table reads each run's scores and last sample only; the files and the JSON (which
    // counts the samples) read them all.
    let keep = if args.out.is_some() || args.json {
        Keep::Everything
    } else {
        Keep::Scores
    };
    let results: Vec<RunResult> = jobs
        .par_iter()
        .map(|job| {
            let mut c = config.clone();
            c.set_phi1_mode(job.phi1);
            omniservo_sim::run_keeping(&c, job.start, keep)
        })
        .collect();
    let mut csv_names = Vec::new();
    if let Some(dir) = &args.out {
        csv_names = csv::write_runs(dir, &results)?;
        figures::write_all(dir, &results, &config.robot)?;
        json::write(
            &dir.join("summary.json"),
            &json::document(&config, &jobs, &results, &csv_names),
        )?;
        omniservo_report::html::write_report(dir).map_err(|e| CliError::Failed(e.to_string()))?;
    }
    if args.json {
        json::print(&json::document(&config, &jobs, &results, &csv_names))?;
    } else {
        table::print(&config, &jobs, &results);
    }
    Ok(())
}

/// The config file (if any), then the flags over it, validated.
pub fn build_config(args: &SimulateArgs) -> Result<Config, CliError> {
    let mut config = match &args.config {
        Some(path) => crate::config::load_config(path)?,
        None => Config::default(),
    };
    apply_flags(args, &mut config);
    crate::config::apply_camera(
        &mut config.robot.camera,
        args.camera,
        args.calibration.as_deref(),
    )?;
    config.validate()?;
    Ok(config)
}

fn apply_flags(args: &SimulateArgs, c: &mut Config) {
    if let Some(n) = args.noise_px {
        c.sim.noise_px = n;
    }
    if let Some(t) = args.noise_correlation {
        c.sim.noise_correlation_s = t;
    }
    if let Some(n) = args.points {
        c.sim.points = n;
    }
    if let Some(s) = args.scene {
        c.sim.scene = s.kind();
    }
    if let Some(s) = args.seed {
        c.sim.seed = s;
    }
    if let Some(t) = args.tau {
        c.robot.paper.tau = t;
    }
    if let Some(e) = args.boundary_layer {
        c.robot.paper.boundary_layer = Some(e);
    }
    if let Some(n) = args.image_noise {
        c.sim.image_noise = n;
    }
    if let Some(g) = args.illumination {
        c.sim.illumination = g;
    }
    if let Some(dt) = args.dt {
        c.sim.dt = dt;
    }
    if let Some(&p) = args.phi1.first() {
        c.set_phi1_mode(phi1_mode(p));
    }
    if let Some(law) = args.law {
        c.robot.law = law.kind();
        if law.kind().prefers_msac() && args.estimator.is_none() {
            c.robot.estimator = Estimator::Msac;
        }
    }
    if let Some(m) = args.measure {
        c.sim.measure = match m {
            MeasureArg::Points => Measure::Points,
            MeasureArg::Images => Measure::Images,
        };
        // Wide-baseline matches always hold some wrong ones: MSAC. (And, unless set, the
        // 1 m pre-motion of images: `PremotionConfig::resolve`.)
        if m == MeasureArg::Images && args.estimator.is_none() {
            c.robot.estimator = Estimator::Msac;
        }
    }
    if let Some(e) = args.estimator {
        c.robot.estimator = e.estimator();
    }
    apply_faults(args, c);
    if let Some(t) = args.tensor {
        c.sim.tensor = match t {
            TensorArg::Images => TensorSource::Images,
            TensorArg::Oracle => TensorSource::Oracle,
        };
    }
}

fn apply_faults(args: &SimulateArgs, c: &mut Config) {
    let f = &mut c.sim.faults;
    let set = |slot: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *slot = v;
        }
    };
    set(&mut f.outliers, args.outliers);
    set(&mut f.mismatches, args.mismatches);
    set(&mut f.dropout, args.dropout);
    set(&mut f.dropped_frames, args.dropped_frames);
    set(&mut f.latency_s, args.latency);
    set(&mut f.xi_error, args.xi_error);
    set(&mut f.phi1_error_deg, args.phi1_error);
    if let Some(e) = args.centre_error {
        f.centre_error_px = e;
    }
    let sat = &mut c.robot.limits;
    for (slot, v) in [
        (&mut sat.v_max, args.v_max),
        (&mut sat.omega_max, args.omega_max),
        (&mut sat.accel_max, args.accel_max),
        (&mut sat.alpha_max, args.alpha_max),
    ] {
        if v.is_some() {
            *slot = v;
        }
    }
}

fn phi1_mode(p: Phi1Arg) -> Phi1Mode {
    match p {
        Phi1Arg::Known => Phi1Mode::Known,
        Phi1Arg::Zero => Phi1Mode::Zero,
        Phi1Arg::Estimated => Phi1Mode::Estimated,
    }
}

/// A start typed by the user as a pose, refused unless it stands inside the room: a run from
/// outside would end at once (or print a 300-digit distance for `--start 1e308,0,0`).
pub fn start_pose(flag: &str, s: StartArg, config: &Config) -> Result<Pose2, CliError> {
    let room = config.sim.room;
    if !room.contains(s.x, s.y) {
        return Err(CliError::bad(format!(
            "{flag} {},{},{}: outside the room (x in [{}, {}] m, y in [{}, {}] m)",
            compact(s.x),
            compact(s.y),
            compact(s.phi_deg),
            room.x_min,
            room.x_max,
            room.y_min,
            room.y_max
        )));
    }
    Ok(Pose2::from_degrees(s.x, s.y, s.phi_deg))
}

/// One start from --start (a run per --phi1 value), or Table 1 (restricted to the --phi1
/// blocks): the paper's two blocks and, for the paper's law, a third with φ1 estimated from
/// the images.
fn jobs(args: &SimulateArgs, config: &Config) -> Result<Vec<Job>, CliError> {
    let mut blocks: Vec<Phi1Mode> = Vec::new();
    for mode in args.phi1.iter().map(|&p| phi1_mode(p)) {
        if !blocks.contains(&mode) {
            blocks.push(mode);
        }
    }
    Ok(match args.start {
        Some(s) => {
            let start = start_pose("--start", s, config)?;
            if blocks.is_empty() {
                blocks.push(config.phi1_mode());
            }
            blocks
                .into_iter()
                .map(|phi1| Job {
                    start,
                    phi1,
                    paper: None,
                })
                .collect()
        }
        None => {
            let wanted = |mode| blocks.is_empty() || blocks.contains(&mode);
            let mut jobs: Vec<Job> = omniservo_sim::TABLE1
                .iter()
                .filter(|cell| wanted(cell.phi1))
                .map(|cell| Job {
                    start: cell.start_pose(),
                    phi1: cell.phi1,
                    paper: Some(*cell),
                })
                .collect();
            // The paper has no such block: no values to set beside ours. The robust law needs
            // no φ1, so its table has the paper's two blocks only.
            let paper_law = config.robot.law == omniservo_sim::LawKind::Paper;
            if blocks.contains(&Phi1Mode::Estimated) || (blocks.is_empty() && paper_law) {
                jobs.extend(omniservo_sim::TABLE1[..4].iter().map(|cell| Job {
                    start: cell.start_pose(),
                    phi1: Phi1Mode::Estimated,
                    paper: None,
                }));
            }
            jobs
        }
    })
}
