//! The terminal table of `omniservo simulate`: one row per run, Table 1's beside the paper's.

use crate::simulate::Job;
use omniservo_sim::{Config, LawKind, RunResult};

/// What stands in a column that means nothing for the run's law (φ1, the switch to (16) and
/// the tracking error of (17) are the paper's law's alone).
const NOT_APPLICABLE: &str = "—";

/// Prints one row per run; Table 1 runs carry the paper's final location beside ours.
pub fn print(config: &Config, jobs: &[Job], results: &[RunResult]) {
    let s = &config.sim;
    let paper_law = config.robot.law == LawKind::Paper;
    crate::outln!(
        "omniservo simulate — camera {}, {} points, noise {} px, dt {} s, tau {} s, estimator {}, tensor {}",
        camera_name(&config.robot.camera),
        s.points,
        s.noise_px,
        s.dt,
        config.robot.paper.tau,
        config.robot.estimator.name(),
        serde_name(&s.tensor),
    );
    let paper = jobs.iter().any(|j| j.paper.is_some());
    if paper {
        crate::outln!("Final location (Table 1 of the paper, §5.1): ours | paper");
    }
    crate::outln!(
        "{:<18} {:<6} {:>8} {:>8} {:>7}{} {:>9} {:>9}  outcome",
        "start (m, m, °)",
        "φ1",
        "x (cm)",
        "y (cm)",
        "φ (°)",
        if paper {
            " | paper x    y      φ    "
        } else {
            ""
        },
        "switch s",
        "MSE",
    );
    for (job, r) in jobs.iter().zip(results) {
        let f = r.final_pose;
        let paper_cols = match job.paper {
            Some(c) => format!(
                " | {:>6.2} {:>6.2} {:>6.2}  ",
                c.paper_final.0, c.paper_final.1, c.paper_final.2
            ),
            None if paper => " |                      ".to_string(),
            None => String::new(),
        };
        let (phi1, switch, mse) = if paper_law {
            (
                r.phi1_estimated.map_or(r.phi1.name().to_string(), |p| {
                    format!("{:.1}°", p.to_degrees())
                }),
                r.switch_time.map_or("-".into(), |t| format!("{t:.2}")),
                r.tracking_mse.map_or("-".into(), |m| format!("{m:.1e}")),
            )
        } else {
            let na = || NOT_APPLICABLE.to_string();
            (na(), na(), na())
        };
        crate::outln!(
            "{:<18} {:<6} {:>8.2} {:>8.2} {:>7.2}{} {:>9} {:>9}  {}{}",
            format!(
                "({}, {}, {})",
                r.start.x,
                r.start.y,
                round2(r.start.phi.to_degrees())
            ),
            phi1,
            round2(f.x * 100.0),
            round2(f.y * 100.0),
            round2(omniservo::geometry::wrap_angle(f.phi).to_degrees()),
            paper_cols,
            switch,
            mse,
            r.outcome.name(),
            r.failure
                .as_ref()
                .map_or(String::new(), |f| format!(" ({f})")),
        );
    }
}

/// `x` to two decimals, a rounded −0 printed as 0.
fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0 + 0.0
}

fn serde_name<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// The camera in a header: the calibration file's name and model, "custom", or the preset.
fn camera_name(s: &omniservo_config::CameraConfig) -> String {
    match (&s.calibration, &s.calibrated, s.model) {
        (Some(file), Some(c), _) => format!(
            "{} ({})",
            file.file_name().unwrap_or_default().to_string_lossy(),
            c.model()
        ),
        (_, _, Some(_)) => "custom".into(),
        _ => s.preset.name().into(),
    }
}
