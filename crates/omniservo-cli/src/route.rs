//! `omniservo teach`, `repeat` and `route`: routes in the simulator (docs/teach-repeat.md).

use crate::args::{RepeatArgs, RouteArgs, TeachArgs};
use crate::error::CliError;
use crate::repeat_out::{footprints, key_glyphs, png, taught_xy};
use omniservo::route::Direction;
use omniservo::Pose2;
use omniservo_calib::CameraConfig;
use omniservo_report::route::plan;
use omniservo_route::{Route, TeachParams};
use omniservo_sim::repeat::{repeat as run_repeat, RepeatResult, RepeatSetup};
use omniservo_sim::teach::{teach as run_teach, TeachSetup};
use omniservo_sim::World;
use std::path::{Path, PathBuf};

/// What route.json's `source` says of the reference room.
const REFERENCE: &str = "reference";

pub(crate) fn positive(name: &str, value: f64, max: f64) -> Result<(), CliError> {
    if value.is_finite() && value > 0.0 && value <= max {
        return Ok(());
    }
    Err(CliError::bad(format!(
        "{name} {value}: must be in (0, {max}]"
    )))
}

pub(crate) fn samples(n: u32) -> Result<u32, CliError> {
    if (1..=8).contains(&n) {
        return Ok(n);
    }
    Err(CliError::bad(format!("--samples {n}: must be 1 ..= 8")))
}

/// Gaussian image noise, gray levels.
pub(crate) fn image_noise(sigma: f64) -> Result<(), CliError> {
    if sigma.is_finite() && (0.0..=50.0).contains(&sigma) {
        return Ok(());
    }
    Err(CliError::bad(format!(
        "--image-noise {sigma}: must be in [0, 50]"
    )))
}

/// Reads `x,y` waypoints.
fn waypoints(path: &Path) -> Result<Vec<(f64, f64)>, CliError> {
    use crate::columns::{columns, number};
    let rows = columns(path, ["x", "y"]).map_err(|e| CliError::bad(format!("waypoints {e}")))?;
    rows.into_iter()
        .map(|(line, [x, y])| match (number(&x), number(&y)) {
            (Some(x), Some(y)) => Ok((x, y)),
            _ => Err(CliError::bad(format!(
                "waypoints '{}': line {line}: x and y must be finite numbers",
                path.display()
            ))),
        })
        .collect()
}

/// `omniservo teach`.
pub fn teach(args: &TeachArgs) -> Result<(), CliError> {
    positive("--speed", args.speed, 2.0)?;
    positive("--key-distance", args.key_distance, 20.0)?;
    positive("--key-turn-deg", args.key_turn_deg, 180.0)?;
    let world = World::load_or_reference(args.world.as_deref())
        .map_err(|e| CliError::bad(e.to_string()))?;
    let points = waypoints(&args.path)?;
    for &(x, y) in &points {
        if !world.room.is_free(x, y, 0.2) {
            return Err(CliError::bad(format!(
                "waypoint ({x}, {y}) is outside the world or within 0.2 m of a wall or box"
            )));
        }
    }
    let setup = TeachSetup {
        camera: CameraConfig::preset(args.camera.preset()),
        speed: args.speed,
        samples: samples(args.samples)?,
        params: TeachParams {
            key_distance_m: args.key_distance,
            key_turn_rad: args.key_turn_deg.to_radians(),
            ..TeachParams::default()
        },
        ..TeachSetup::default()
    };
    let mut route = run_teach(&world, &points, &setup).map_err(|e| {
        use omniservo_route::TeachError;
        use omniservo_sim::teach::TeachRunError as E;
        match e {
            // What the waypoints asked for.
            E::Waypoints(_) | E::Collision { .. } | E::Teach(TeachError::TooShort(_)) => {
                CliError::bad(e.to_string())
            }
            E::Teach(_) => CliError::Failed(e.to_string()),
        }
    })?;
    route.file.source = match &args.world {
        Some(p) => std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.clone())
            .display()
            .to_string(),
        None => REFERENCE.into(),
    };
    route
        .save(&args.out)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    crate::outln!(
        "{}: {} key images, {:.1} m, {} turns",
        args.out.display(),
        route.file.key_images.len(),
        route.file.length_m,
        route.file.turns
    );
    Ok(())
}

pub(crate) fn load_route(dir: &Path) -> Result<Route, CliError> {
    Route::load(dir).map_err(|e| CliError::bad(e.to_string()))
}

/// The world a route is repeated or drawn in: `--world`, else route.json's source.
pub(crate) fn route_world(route: &Route, given: Option<&Path>) -> Result<World, CliError> {
    let source = route.file.source.as_str();
    let path: Option<PathBuf> = match given {
        Some(p) => Some(p.into()),
        None if source.is_empty() || source == REFERENCE => None,
        None => Some(source.into()),
    };
    if let (None, Some(p)) = (given, &path) {
        if !p.exists() {
            return Err(CliError::bad(format!(
                "the route's world '{}' is not there: give --world FILE",
                p.display()
            )));
        }
    }
    World::load_or_reference(path.as_deref()).map_err(|e| CliError::bad(e.to_string()))
}

/// `omniservo repeat`.
pub fn repeat(args: &RepeatArgs) -> Result<(), CliError> {
    positive("--speed", args.speed, 2.0)?;
    positive("--illumination", args.illumination, 4.0)?;
    image_noise(args.image_noise)?;
    let route = load_route(&args.route)?;
    let world = route_world(&route, args.world.as_deref())?;
    let mut setup = RepeatSetup {
        direction: if args.reverse {
            Direction::Reverse
        } else {
            Direction::Forward
        },
        start: args.start.map(|s| Pose2::from_degrees(s.x, s.y, s.phi_deg)),
        image_noise: args.image_noise,
        illumination: args.illumination,
        seed: args.seed,
        samples: samples(args.samples)?,
        ..RepeatSetup::default()
    };
    setup.params.follower.speed = args.speed;
    let result = run_repeat(&route, &world, &setup).map_err(|e| CliError::bad(e.to_string()))?;
    if let Some(dir) = &args.out {
        crate::repeat_out::write_out(dir, &route, &world, &result)?;
    }
    if args.json {
        let text =
            serde_json::to_string_pretty(&result).map_err(|e| CliError::Failed(e.to_string()))?;
        crate::outln!("{text}");
    } else {
        print_result(&result);
    }
    if result.outcome != "reached" {
        return Err(CliError::Failed(format!(
            "the repeat failed ({}): {}",
            result.failure_kind.unwrap_or("?"),
            result.reason.as_deref().unwrap_or("")
        )));
    }
    Ok(())
}

fn print_result(r: &RepeatResult) {
    crate::outln!(
        "{} ({:?}): cross-track RMSE {:.2} cm, max {:.2} cm; final {:.2} cm, {:.3}°; {} key images, {:.1} m in {:.1} s",
        r.outcome,
        r.direction,
        100.0 * r.cross_track_rmse_m,
        100.0 * r.cross_track_max_m,
        100.0 * r.final_position_error_m,
        r.final_heading_error_deg,
        r.key_images_passed,
        r.distance_m,
        r.duration_s
    );
    if let Some(reason) = &r.reason {
        crate::outln!("stopped: {reason}");
    }
}

/// `omniservo route`.
pub fn summary(args: &RouteArgs) -> Result<(), CliError> {
    let route = load_route(&args.route)?;
    let f = &route.file;
    crate::outln!(
        "route {} (version {}), taught in {}",
        args.route.display(),
        f.version,
        if f.source.is_empty() { "?" } else { &f.source }
    );
    crate::outln!(
        "{} key images, {:.1} m, {} turns, {:.2} m/s, {} frames",
        f.key_images.len(),
        f.length_m,
        f.turns,
        f.speed,
        route.odometry.len()
    );
    crate::outln!("key rule: {}", f.key_rule);
    let scales: Vec<f64> = f.legs.iter().map(|l| l.scale_m).collect();
    let features: Vec<usize> = f.legs.iter().map(|l| l.features).collect();
    let (smin, smax) = scales
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), s| (a.min(*s), b.max(*s)));
    let (fmin, fmax) = features
        .iter()
        .fold((usize::MAX, 0), |(a, b), s| (a.min(*s), b.max(*s)));
    crate::outln!(
        "legs: {} m to {} m apart, {fmin} to {fmax} features each",
        round(smin),
        round(smax)
    );
    crate::outln!("key,x,y,phi_deg,distance_m,features_to_next");
    for (k, key) in f.key_images.iter().enumerate() {
        let next = features.get(k).map_or(String::new(), |n| n.to_string());
        crate::outln!(
            "{k},{:.3},{:.3},{:.2},{:.2},{next}",
            key.pose.x,
            key.pose.y,
            key.pose.phi.to_degrees(),
            key.distance_m
        );
    }
    if let Some(path) = &args.plot {
        let footprints = match route_world(&route, args.world.as_deref()) {
            Ok(w) => footprints(&w),
            Err(_) if args.world.is_none() => Vec::new(),
            Err(e) => return Err(e),
        };
        png(
            &plan(
                &format!("route {}", args.route.display()),
                &footprints,
                &taught_xy(&route),
                None,
                &key_glyphs(&route),
            ),
            path,
        )?;
        crate::outln!("plan: {}", path.display());
    }
    Ok(())
}

fn round(x: f64) -> String {
    format!("{x:.2}")
}
