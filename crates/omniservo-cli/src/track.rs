//! `omniservo track DIR`: the §5.2 offline study on a folder of images — features tracked
//! through the sequence, the tensor estimated per frame against the first (initial) and the
//! target frame, and the controller's outputs and velocities.

use crate::args::{FeatureArg, TrackArgs};
use crate::error::CliError;
use image::GrayImage;
use nalgebra::Point2;
use omniservo::tensor::msac;
use omniservo::{
    control::Observation, Bearing, BearingTriplet, Controller, Estimator, LawParams, RobustParams,
    Tensor1D, TwoStepLaw,
};
use omniservo_vision::features::{describe, match_features, DescriptorParams, MatchParams};
use omniservo_vision::track::{
    shi_tomasi, track_sequence, CornerParams, LkParams, Pyramid, Tracks,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

const IMAGE_EXTENSIONS: [&str; 6] = ["png", "jpg", "jpeg", "pgm", "pnm", "ppm"];

/// The image files of a folder in name order; other files are left out.
fn image_files(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| CliError::bad(format!("cannot read folder '{}': {e}", dir.display())))?;
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .and_then(|x| x.to_str())
                    .is_some_and(|x| IMAGE_EXTENSIONS.contains(&x.to_ascii_lowercase().as_str()))
        })
        .collect();
    files.sort();
    if files.len() < 2 {
        return Err(CliError::bad(format!(
            "'{}' holds {} image(s) (png, jpg, pgm); tracking needs at least 2",
            dir.display(),
            files.len()
        )));
    }
    Ok(files)
}

/// Decodes every frame to grayscale; all must have the first one's size (also `omniservo centre`).
pub(crate) fn load(files: &[PathBuf]) -> Result<Vec<GrayImage>, CliError> {
    let mut frames: Vec<GrayImage> = Vec::with_capacity(files.len());
    for f in files {
        let img = image::open(f)
            .map_err(|e| CliError::bad(format!("cannot read image '{}': {e}", f.display())))?
            .to_luma8();
        if img.width() < 64 || img.height() < 64 {
            return Err(CliError::bad(format!(
                "image '{}' is too small ({}×{})",
                f.display(),
                img.width(),
                img.height()
            )));
        }
        if let Some(first) = frames.first() {
            if first.dimensions() != img.dimensions() {
                return Err(CliError::bad(format!(
                    "image '{}' is {}×{}, the first is {}×{}: mixed sizes",
                    f.display(),
                    img.width(),
                    img.height(),
                    first.width(),
                    first.height()
                )));
            }
        }
        frames.push(img);
    }
    Ok(frames)
}

fn target_index(spec: &str, n: usize) -> Result<usize, CliError> {
    let k = match spec {
        "first" => 0,
        "last" => n - 1,
        s => s.parse::<usize>().map_err(|_| {
            CliError::bad(format!(
                "--target '{s}': expected first, last or a frame index"
            ))
        })?,
    };
    if k >= n {
        return Err(CliError::bad(format!(
            "--target {k}: the folder has {n} frames"
        )));
    }
    Ok(k)
}

/// Corners of the first frame matched afresh in every frame (descriptors aligned with the
/// radial direction, ratio test, mutual check): `positions[id][k]` is where corner `id` of
/// the first frame was matched in frame k. `on_frame` sees each frame's detection,
/// description and matching time.
fn match_sequence(
    frames: &[GrayImage],
    corners: &CornerParams,
    centre: Point2<f64>,
    valid: impl Fn(f64, f64) -> bool,
    mut on_frame: impl FnMut(std::time::Duration),
) -> Tracks {
    let params = DescriptorParams::default();
    let side = |img: &GrayImage| {
        let pyr = Pyramid::new(img, 4);
        let c = shi_tomasi(&pyr.levels[0], corners, &valid);
        describe(&pyr, centre, &c, &params)
    };
    let first = side(&frames[0]);
    let mut positions: Vec<Vec<Option<Point2<f64>>>> =
        first.iter().map(|d| vec![Some(d.position)]).collect();
    for frame in &frames[1..] {
        let clock = std::time::Instant::now();
        let found = match_features(&first, &side(frame), &MatchParams::default());
        on_frame(clock.elapsed());
        let mut now = vec![None; positions.len()];
        for m in found {
            now[m.a] = Some(m.pb);
        }
        for (p, n) in positions.iter_mut().zip(now) {
            p.push(n);
        }
    }
    Tracks { positions }
}

/// One frame's estimate and the controller's response.
#[derive(Debug, Clone, Serialize)]
struct FrameEstimate {
    frame: usize,
    triplets: usize,
    inliers: Option<usize>,
    tensor: Option<[f64; 8]>,
    xi1: Option<f64>,
    xi2: Option<f64>,
    v: Option<f64>,
    omega: Option<f64>,
    mode: Option<&'static str>,
    error: Option<String>,
}

#[derive(Serialize)]
struct Summary<'a> {
    frames: usize,
    target_frame: usize,
    features: usize,
    tracked_to_target: usize,
    estimated_frames: usize,
    /// Wall time of pyramids + tracking per frame pair, milliseconds, one thread.
    track_ms_per_frame: f64,
    /// Median |Δξ| between consecutive estimated frames: the §5.2 stability figure.
    xi1_jitter: Option<f64>,
    xi2_jitter: Option<f64>,
    /// Median |ξ[k+1] − 2ξ[k] + ξ[k−1]|: the jitter with the steady trend of the motion
    /// taken out.
    xi1_roughness: Option<f64>,
    xi2_roughness: Option<f64>,
    estimates: &'a [FrameEstimate],
}

/// How pixels become bearings: from a projection centre alone, or through a camera model.
enum Bearings {
    Centre([f64; 2]),
    Camera(Box<omniservo::Camera>),
}

impl Bearings {
    fn bearing(&self, p: &Point2<f64>) -> Option<Bearing> {
        match self {
            Self::Centre(c) => Some(Bearing::new((p.x - c[0]).atan2(p.y - c[1]))),
            Self::Camera(cam) => Bearing::from_pixel(cam.as_ref(), p),
        }
    }
}

/// The bearing model and the projection centre from --centre, --config and --calibration.
fn bearings(args: &TrackArgs, size: (u32, u32)) -> Result<(Bearings, [f64; 2]), CliError> {
    let (path, cam) = match (&args.config, &args.calibration) {
        (Some(path), _) => (path, crate::config::load_config(path)?.camera()),
        (None, Some(path)) => (
            path,
            omniservo_calib::load_named(path, None)
                .map_err(|e| CliError::bad(e.to_string()))?
                .camera,
        ),
        (None, None) => {
            let c = args.centre.ok_or_else(|| {
                CliError::bad(
                    "--centre U0,V0, --config FILE or --calibration FILE (a camera model) is required",
                )
            })?;
            return Ok((Bearings::Centre(c), c));
        }
    };
    if cam.size() != size {
        return Err(CliError::bad(format!(
            "'{}': the camera's images are {}×{}, the folder's {}×{}",
            path.display(),
            cam.size().0,
            cam.size().1,
            size.0,
            size.1
        )));
    }
    let pp = cam.principal_point();
    let c = args.centre.unwrap_or([pp.x, pp.y]);
    Ok((Bearings::Camera(Box::new(cam)), c))
}

fn estimate_frames(
    args: &TrackArgs,
    model: &Bearings,
    tracks: &Tracks,
    n: usize,
    target: usize,
) -> Vec<FrameEstimate> {
    let estimator = args.estimator.estimator();
    let mut law = TwoStepLaw::new(LawParams::default());
    let mut started: Option<usize> = None;
    (0..n)
        .map(|k| {
            let ids = tracks.alive_in(&[0, k, target]);
            let trip: Vec<BearingTriplet> = ids
                .iter()
                .filter_map(|&i| {
                    let at = |f: usize| model.bearing(&tracks.positions[i][f]?);
                    Some(BearingTriplet::new(at(0)?, at(k)?, at(target)?))
                })
                .collect();
            let mut row = FrameEstimate {
                frame: k,
                triplets: trip.len(),
                inliers: None,
                tensor: None,
                xi1: None,
                xi2: None,
                v: None,
                omega: None,
                mode: None,
                error: None,
            };
            let est = if estimator == Estimator::Msac {
                msac(&trip, &RobustParams::default()).map(|r| (r.estimate, Some(r.inliers.len())))
            } else {
                estimator.estimate(&trip).map(|e| (e, None))
            };
            let normalized = est.and_then(|(e, inl)| Ok((e.tensor.normalized()?, inl)));
            match normalized {
                Ok((t, inl)) => {
                    fill(&mut row, &t, inl);
                    let t0 = started.get_or_insert(k);
                    if *t0 == k {
                        let _ = law.begin(&Observation::tensor_only(t));
                    }
                    match law.update((k - *t0) as f64 * args.dt, &Observation::tensor_only(t)) {
                        Ok(out) => {
                            row.v = Some(out.command.v);
                            row.omega = Some(out.command.omega);
                            row.mode = Some(out.mode.name());
                        }
                        Err(e) => row.error = Some(e.to_string()),
                    }
                }
                Err(e) => row.error = Some(e.to_string()),
            }
            row
        })
        .collect()
}

fn fill(row: &mut FrameEstimate, t: &Tensor1D, inliers: Option<usize>) {
    let [a, b] = t.outputs();
    row.tensor = Some(t.0);
    row.xi1 = Some(a);
    row.xi2 = Some(b);
    row.inliers = inliers;
}

fn jitter(est: &[FrameEstimate], pick: fn(&FrameEstimate) -> Option<f64>) -> Option<f64> {
    let mut d: Vec<f64> = est
        .windows(2)
        .filter_map(|w| Some((pick(&w[1])? - pick(&w[0])?).abs()))
        .collect();
    d.sort_by(f64::total_cmp);
    d.get(d.len() / 2).copied()
}

fn roughness(est: &[FrameEstimate], pick: fn(&FrameEstimate) -> Option<f64>) -> Option<f64> {
    let mut d: Vec<f64> = est
        .windows(3)
        .filter_map(|w| Some((pick(&w[2])? - 2.0 * pick(&w[1])? + pick(&w[0])?).abs()))
        .collect();
    d.sort_by(f64::total_cmp);
    d.get(d.len() / 2).copied()
}

/// `omniservo track DIR`.
pub fn run(args: &TrackArgs) -> Result<(), CliError> {
    if !(args.dt.is_finite() && args.dt > 0.0) {
        return Err(CliError::bad(format!("--dt {}: must be > 0 s", args.dt)));
    }
    let files = image_files(&args.dir)?;
    let frames = load(&files)?;
    let target = target_index(&args.target, frames.len())?;
    let (model, c) = bearings(args, frames[0].dimensions())?;
    let (r0, r1) = args.radii.map_or((0.0, f64::INFINITY), |r| (r[0], r[1]));
    let first = &frames[0];
    // Features where the whole window is away from the centre's blind spot, inside the ring
    // and on lit pixels (outside a mirror an image is black).
    let valid = |x: f64, y: f64| {
        let r = (x - c[0]).hypot(y - c[1]);
        r >= r0 && r <= r1 && {
            let (w, h) = (first.width() as f64, first.height() as f64);
            x > 16.0
                && y > 16.0
                && x < w - 17.0
                && y < h - 17.0
                && first.get_pixel(x as u32, y as u32).0[0] > 8
        }
    };
    let corners = CornerParams {
        max_corners: args.max_corners.max(1),
        ..CornerParams::default()
    };
    let mut elapsed = std::time::Duration::ZERO;
    let tracks = match args.features {
        FeatureArg::Track => track_sequence(&frames, &corners, &LkParams::default(), valid, |d| {
            elapsed += d
        }),
        FeatureArg::Match => {
            match_sequence(&frames, &corners, Point2::from(c), valid, |d| elapsed += d)
        }
    };
    let track_ms = elapsed.as_secs_f64() * 1e3 / (frames.len() - 1) as f64;
    let estimates = estimate_frames(args, &model, &tracks, frames.len(), target);
    if let Some(out) = &args.out {
        write_outputs(out, &tracks, &estimates)?;
    }
    let summary = Summary {
        frames: frames.len(),
        target_frame: target,
        features: tracks.positions.len(),
        tracked_to_target: tracks.alive_in(&[0, target]).len(),
        estimated_frames: estimates.iter().filter(|e| e.tensor.is_some()).count(),
        track_ms_per_frame: track_ms,
        xi1_jitter: jitter(&estimates, |e| e.xi1),
        xi2_jitter: jitter(&estimates, |e| e.xi2),
        xi1_roughness: roughness(&estimates, |e| e.xi1),
        xi2_roughness: roughness(&estimates, |e| e.xi2),
        estimates: &estimates,
    };
    if args.json {
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| CliError::io("cannot encode JSON", e))?;
        crate::output::print_document(&text)?;
    } else {
        let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.4}"));
        crate::outln!(
            "{} frames, target frame {}, {} features, {} tracked from the first to the target frame, tensor estimated in {} frames; median frame-to-frame |Δξ1| {}, |Δξ2| {}",
            summary.frames, target, summary.features, summary.tracked_to_target, summary.estimated_frames, f(summary.xi1_jitter), f(summary.xi2_jitter)
        );
    }
    Ok(())
}

fn write_outputs(out: &Path, tracks: &Tracks, estimates: &[FrameEstimate]) -> Result<(), CliError> {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", out.display()), e))?;
    let err = |p: &Path| {
        let p = p.display().to_string();
        move |e: csv::Error| CliError::io(&format!("cannot write '{p}'"), e)
    };
    let path = out.join("tracks.csv");
    let mut w = csv::Writer::from_path(&path).map_err(err(&path))?;
    w.write_record(["frame", "id", "u", "v"])
        .map_err(err(&path))?;
    let frames = tracks.positions.first().map_or(0, Vec::len);
    for f in 0..frames {
        for (id, t) in tracks.positions.iter().enumerate() {
            if let Some(p) = t[f] {
                w.write_record([
                    f.to_string(),
                    id.to_string(),
                    p.x.to_string(),
                    p.y.to_string(),
                ])
                .map_err(err(&path))?;
            }
        }
    }
    w.flush()
        .map_err(|e| CliError::io("cannot write tracks.csv", e))?;
    let path = out.join("estimates.csv");
    let mut w = csv::Writer::from_path(&path).map_err(err(&path))?;
    let mut header = vec![
        "frame", "triplets", "inliers", "xi1", "xi2", "v", "omega", "mode", "error",
    ];
    header.extend(Tensor1D::NAMES);
    w.write_record(&header).map_err(err(&path))?;
    let o = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    for e in estimates {
        let mut r = vec![
            e.frame.to_string(),
            e.triplets.to_string(),
            e.inliers.map_or(String::new(), |n| n.to_string()),
            o(e.xi1),
            o(e.xi2),
            o(e.v),
            o(e.omega),
            e.mode.unwrap_or("").to_string(),
            e.error.clone().unwrap_or_default(),
        ];
        r.extend((0..8).map(|k| o(e.tensor.map(|t| t[k]))));
        w.write_record(&r).map_err(err(&path))?;
    }
    w.flush()
        .map_err(|e| CliError::io("cannot write estimates.csv", e))
}
