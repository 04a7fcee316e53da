//! The figures of the paper's §5.1 built from runs: paths (Fig. 4b), states (4c), outputs
//! (5a), velocities (5b), tensor elements (6), image points (7), and |det M| against T_h;
//! for the robust law, its localization error instead of the last two.

use crate::figure::{Figure, Glyph, Panel, Rule, Series, Style};
use omniservo::{Mode, Tensor1D};
use omniservo_record::{LawKind, Phase, RunResult, Sample};

/// At most this many points per series: enough for any screen, small files.
const MAX_POINTS: usize = 4000;

/// What the figures need of a run's configuration: the law, step 1's length τ and the
/// switching threshold T_h of (20).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Context {
    pub law: LawKind,
    pub tau: f64,
    pub threshold: f64,
}

/// A run's name in legends: its start, and for the paper's law its φ1 mode (Table 1's block).
pub fn run_label(r: &RunResult, config: &Context) -> String {
    let start = format!(
        "({}, {}, {}°)",
        r.start.x,
        r.start.y,
        (r.start.phi.to_degrees() * 100.0).round() / 100.0
    );
    match config.law {
        LawKind::Paper => format!("{start} φ1 {}", r.phi1.name()),
        LawKind::Robust | LawKind::Pbvs | LawKind::Epipolar | LawKind::Homography => start,
    }
}

/// A figure's title, with the paper's figure it reproduces when the run is the paper's law.
fn title(config: &Context, what: String, paper_figure: &str) -> String {
    match config.law {
        LawKind::Paper => format!("{what} (cf. Fig. {paper_figure})"),
        LawKind::Robust => what,
        LawKind::Pbvs => format!("{what}, pbvs peer"),
        LawKind::Epipolar => format!("{what}, epipolar peer"),
        LawKind::Homography => format!("{what}, homography peer"),
    }
}

fn thin(samples: &[Sample]) -> impl Iterator<Item = &Sample> {
    let step = samples.len().div_ceil(MAX_POINTS).max(1);
    let last = samples.len().saturating_sub(1);
    samples
        .iter()
        .enumerate()
        .filter(move |(i, _)| i % step == 0 || *i == last)
        .map(|(_, s)| s)
}

fn control(samples: &[Sample]) -> Vec<Sample> {
    samples
        .iter()
        .filter(|s| matches!(s.phase, Phase::Control(_)))
        .cloned()
        .collect()
}

fn series(name: String, color: usize, style: Style, points: Vec<(f64, f64)>) -> Series {
    Series {
        name,
        points,
        color,
        style,
    }
}

fn panel(title: &str, x: &str, y: &str) -> Panel {
    Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        ..Panel::default()
    }
}

/// The paths on the plane (Fig. 4b): every run, its start and the target as oriented robots.
pub fn paths(runs: &[RunResult], config: &Context) -> Figure {
    let mut p = panel("Paths on the plane", "x (m)", "y (m)");
    p.equal_aspect = true;
    for (i, r) in runs.iter().enumerate() {
        let pts = thin(&r.samples).map(|s| (s.pose.x, s.pose.y)).collect();
        p.series
            .push(series(run_label(r, config), i, Style::Line, pts));
        p.glyphs.push(Glyph {
            x: r.start.x,
            y: r.start.y,
            phi: r.start.phi,
            label: String::new(),
            color: i,
        });
    }
    p.glyphs.push(Glyph::target());
    Figure {
        name: "paths".into(),
        title: title(config, "Robot paths".into(), "4b"),
        panels: vec![p],
        columns: 1,
        size: (900, 900),
    }
}

/// x, y and φ against time for every run (Fig. 4c).
pub fn states(runs: &[RunResult], config: &Context) -> Figure {
    let mut panels = vec![
        panel("x", "t (s)", "x (m)"),
        panel("y", "t (s)", "y (m)"),
        panel("φ", "t (s)", "φ (°)"),
    ];
    for (i, r) in runs.iter().enumerate() {
        let col = |f: fn(&Sample) -> f64| thin(&r.samples).map(|s| (s.t, f(s))).collect();
        panels[0].series.push(series(
            run_label(r, config),
            i,
            Style::Line,
            col(|s| s.pose.x),
        ));
        panels[1].series.push(series(
            run_label(r, config),
            i,
            Style::Line,
            col(|s| s.pose.y),
        ));
        let phi = col(|s| s.pose.phi.to_degrees());
        panels[2]
            .series
            .push(series(run_label(r, config), i, Style::Line, phi));
    }
    Figure {
        name: "states".into(),
        title: title(config, "State variables".into(), "4c"),
        panels,
        columns: 1,
        size: (1000, 1000),
    }
}

/// ξ1 and ξ2 with their references (Fig. 5a), every run.
pub fn outputs(runs: &[RunResult], config: &Context) -> Figure {
    let mut panels = vec![
        panel("ξ1 = T112 + T121", "t (s)", "ξ1"),
        panel("ξ2 = T212 + T221", "t (s)", "ξ2"),
    ];
    for (i, r) in runs.iter().enumerate() {
        let c = control(&r.samples);
        for (k, p) in panels.iter_mut().enumerate() {
            let out = thin(&c)
                .filter_map(|s| Some((s.t, s.outputs?[k])))
                .collect();
            let refs = thin(&c)
                .filter_map(|s| Some((s.t, s.references?[k])))
                .collect();
            p.series
                .push(series(run_label(r, config), i, Style::Line, out));
            let name = if i == 0 {
                format!("ξ{}ᵈ references (dashed)", k + 1)
            } else {
                String::new()
            };
            p.series.push(series(name, i, Style::Dashed, refs));
        }
    }
    Figure {
        name: "outputs".into(),
        title: title(config, "Controlled outputs and references".into(), "5a"),
        panels,
        columns: 1,
        size: (1000, 800),
    }
}

fn step_rules(r: &RunResult, tau: f64) -> Vec<Rule> {
    let mut rules = Vec::new();
    if let Some(t) = r.switch_time {
        rules.push(Rule {
            at: t,
            label: "bounded law (16)".into(),
        });
    }
    if r.samples
        .iter()
        .any(|s| s.phase == Phase::Control(Mode::Orientation))
    {
        rules.push(Rule {
            at: tau,
            label: "step 2 (18)".into(),
        });
    }
    rules
}

/// v and ω of one run with the switch to (16) and the step change marked (Fig. 5b).
pub fn velocities(r: &RunResult, config: &Context, index: usize) -> Figure {
    let c = control(&r.samples);
    let mut v = panel("Translational velocity", "t (s)", "v (m/s)");
    let mut w = panel("Rotational velocity", "t (s)", "ω (rad/s)");
    v.series.push(series(
        "v".into(),
        0,
        Style::Line,
        thin(&c).map(|s| (s.t, s.command.v)).collect(),
    ));
    w.series.push(series(
        "ω".into(),
        1,
        Style::Line,
        thin(&c).map(|s| (s.t, s.command.omega)).collect(),
    ));
    v.vertical = step_rules(r, config.tau);
    w.vertical = v.vertical.clone();
    Figure {
        name: format!("velocities_{}", index + 1),
        title: title(
            config,
            format!("Velocities, {}", run_label(r, config)),
            "5b",
        ),
        panels: vec![v, w],
        columns: 1,
        size: (1000, 700),
    }
}

/// The eight normalized tensor elements of one run (Fig. 6).
pub fn tensor(r: &RunResult, config: &Context, index: usize) -> Figure {
    let c = control(&r.samples);
    let mut t1 = panel("T1 elements", "t (s)", "normalized value");
    let mut t2 = panel("T2 elements", "t (s)", "normalized value");
    for (k, name) in Tensor1D::NAMES.iter().enumerate() {
        let pts = thin(&c)
            .filter_map(|s| Some((s.t, s.tensor?.0[k])))
            .collect();
        let target = if k < 4 { &mut t1 } else { &mut t2 };
        target
            .series
            .push(series((*name).into(), k % 4, Style::Line, pts));
    }
    Figure {
        name: format!("tensor_{}", index + 1),
        title: title(
            config,
            format!("Tensor elements, {}", run_label(r, config)),
            "6",
        ),
        panels: vec![t1, t2],
        columns: 1,
        size: (1000, 800),
    }
}

/// |det M| (scale-free) against the switching threshold T_h of (20).
pub fn determinant(r: &RunResult, config: &Context, index: usize) -> Figure {
    let c = control(&r.samples);
    let mut p = panel("|det M| (T_N = 1)", "t (s)", "|det M|");
    p.series.push(series(
        "|det M|".into(),
        0,
        Style::Line,
        thin(&c).filter_map(|s| Some((s.t, s.det?.abs()))).collect(),
    ));
    p.horizontal.push(Rule {
        at: config.threshold,
        label: format!("T_h = {}", config.threshold),
    });
    p.vertical = step_rules(r, config.tau);
    Figure {
        name: format!("det_{}", index + 1),
        title: format!("Switching test (20), {}", run_label(r, config)),
        panels: vec![p],
        columns: 1,
        size: (1000, 500),
    }
}

/// How well a localizing law knew where it was: its belief minus the true pose over time.
pub fn localization(r: &RunResult, config: &Context, index: usize) -> Figure {
    let with: Vec<(f64, f64, f64, f64)> = thin(&r.samples)
        .filter_map(|s| {
            let b = s.belief?;
            let dphi = omniservo::geometry::wrap_angle(b.phi - s.pose.phi).to_degrees();
            Some((
                s.t,
                100.0 * (b.x - s.pose.x),
                100.0 * (b.y - s.pose.y),
                dphi,
            ))
        })
        .collect();
    let mut pos = panel("Position belief − truth", "t (s)", "error (cm)");
    pos.series.push(series(
        "x".into(),
        0,
        Style::Line,
        with.iter().map(|w| (w.0, w.1)).collect(),
    ));
    pos.series.push(series(
        "y".into(),
        1,
        Style::Line,
        with.iter().map(|w| (w.0, w.2)).collect(),
    ));
    let mut head = panel("Heading belief − truth", "t (s)", "error (°)");
    head.series.push(series(
        "φ".into(),
        2,
        Style::Line,
        with.iter().map(|w| (w.0, w.3)).collect(),
    ));
    Figure {
        name: format!("belief_{}", index + 1),
        title: format!("Localization from the images, {}", run_label(r, config)),
        panels: vec![pos, head],
        columns: 1,
        size: (1000, 700),
    }
}

/// Image-point motion (Fig. 7): initial points, current tracks, target points.
pub fn image_points(r: &RunResult, config: &Context, index: usize) -> Figure {
    let im = &r.image;
    let mut p = panel("Image points", "u (px)", "v (px)");
    p.y_down = true;
    p.x_range = Some((0.0, f64::from(im.width.max(1))));
    p.y_range = Some((0.0, f64::from(im.height.max(1))));
    p.equal_aspect = true;
    let n = im.initial.len();
    for k in 0..n {
        let pts: Vec<(f64, f64)> = im
            .current
            .iter()
            .filter_map(|(_, px)| px.get(k).copied().flatten())
            .map(|q| (q.x, q.y))
            .collect();
        if pts.len() > 1 {
            p.series.push(series(String::new(), 6, Style::Line, pts));
        }
    }
    let pick =
        |v: &[Option<nalgebra::Point2<f64>>]| v.iter().flatten().map(|q| (q.x, q.y)).collect();
    p.series.push(series(
        "initial".into(),
        0,
        Style::Markers,
        pick(&im.initial),
    ));
    if let Some((_, last)) = im.current.last() {
        p.series.push(series(
            "current (end)".into(),
            2,
            Style::Markers,
            pick(last),
        ));
    }
    p.series
        .push(series("target".into(), 1, Style::Rings, pick(&im.target)));
    Figure {
        name: format!("image_{}", index + 1),
        title: title(
            config,
            format!("Motion of the image points, {}", run_label(r, config)),
            "7",
        ),
        panels: vec![p],
        columns: 1,
        size: (1024, 800),
    }
}

/// Every figure for a set of runs: the shared ones, then each run's own.
pub fn all(runs: &[RunResult], config: &Context) -> Vec<Figure> {
    let mut figs = vec![
        paths(runs, config),
        states(runs, config),
        outputs(runs, config),
    ];
    for (i, r) in runs.iter().enumerate() {
        figs.push(velocities(r, config, i));
        if r.samples.iter().any(|s| s.belief.is_some()) {
            // A localizing law: the tensor only started it, the determinant never applied.
            figs.push(localization(r, config, i));
        } else {
            figs.push(tensor(r, config, i));
            figs.push(determinant(r, config, i));
        }
        if !r.image.current.is_empty() {
            figs.push(image_points(r, config, i));
        }
    }
    figs
}
