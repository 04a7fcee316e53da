use crate::args::{RenderArgs, StartArg};
use crate::error::CliError;
use nalgebra::Point2;
use omniservo::Pose2;
use omniservo_vision::{RenderedScene, Renderer};
use std::io::Write;

fn pose(s: &StartArg) -> Pose2 {
    Pose2::from_degrees(s.x, s.y, s.phi_deg)
}

/// The poses to render: every --pose, then the --from/--to trajectory.
fn poses(args: &RenderArgs) -> Result<Vec<Pose2>, CliError> {
    let mut v: Vec<Pose2> = args.poses.iter().map(pose).collect();
    match (args.from, args.to) {
        (Some(a), Some(b)) => {
            if args.frames < 2 || args.frames > 100_000 {
                return Err(CliError::bad(format!(
                    "--frames {}: must be 2 ..= 100000",
                    args.frames
                )));
            }
            let (a, b) = (pose(&a), pose(&b));
            let n = (args.frames - 1) as f64;
            v.extend((0..args.frames).map(|k| {
                let s = k as f64 / n;
                Pose2::new(
                    a.x + s * (b.x - a.x),
                    a.y + s * (b.y - a.y),
                    a.phi + s * (b.phi - a.phi),
                )
            }));
        }
        (None, None) => {}
        _ => return Err(CliError::bad("--from and --to go together")),
    }
    if v.is_empty() {
        return Err(CliError::bad(
            "nothing to render: give --pose or --from/--to",
        ));
    }
    Ok(v)
}

/// `omniservo render`.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    if args.samples == 0 || args.samples > 8 {
        return Err(CliError::bad(format!(
            "--samples {}: must be 1 ..= 8",
            args.samples
        )));
    }
    let room = omniservo_sim::World::load_or_reference(args.world.as_deref())
        .map_err(|e| CliError::bad(e.to_string()))?
        .room;
    let poses = poses(args)?;
    for p in &poses {
        if !room.is_free(p.x, p.y, 0.0) {
            return Err(CliError::bad(format!(
                "pose ({}, {}) is outside the room or inside a box",
                p.x, p.y
            )));
        }
    }
    let camera = match &args.calibration {
        Some(file) => {
            omniservo_calib::load_named(file, None)
                .map_err(|e| CliError::bad(e.to_string()))?
                .camera
        }
        None => args.camera.preset().camera().into(),
    };
    let mut renderer = Renderer::new(RenderedScene {
        room,
        camera,
        camera_height: 1.0,
    });
    renderer.samples = args.samples;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", args.out.display()), e))?;
    let list = args.out.join("poses.csv");
    let mut csv = std::fs::File::create(&list)
        .map_err(|e| CliError::io(&format!("cannot write '{}'", list.display()), e))?;
    let _ = writeln!(csv, "frame,file,x,y,phi_deg");
    for (k, p) in poses.iter().enumerate() {
        let name = format!("frame_{k:04}.png");
        let path = args.out.join(&name);
        renderer
            .render(p)
            .save(&path)
            .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))?;
        let _ = writeln!(csv, "{k},{name},{},{},{}", p.x, p.y, p.phi.to_degrees());
    }
    if let Some(points) = &args.truth {
        write_truth(&renderer, &poses, points, &args.out)?;
    }
    crate::outln!("{} frame(s) in {}", poses.len(), args.out.display());
    Ok(())
}

/// Reads `id,u,v` points of the first frame.
fn read_points(path: &std::path::Path) -> Result<Vec<(String, Point2<f64>)>, CliError> {
    let rows = crate::columns::columns(path, ["id", "u", "v"])?;
    rows.into_iter()
        .map(|(line, [id, u, v])| {
            use crate::columns::number;
            match (number(&u), number(&v)) {
                (Some(u), Some(v)) => Ok((id, Point2::new(u, v))),
                _ => Err(CliError::bad(format!(
                    "'{}': line {line}: u, v must be numbers",
                    path.display()
                ))),
            }
        })
        .collect()
}

/// The exact image motion of the points from the first frame to every frame.
fn write_truth(
    r: &Renderer,
    poses: &[Pose2],
    points: &std::path::Path,
    out: &std::path::Path,
) -> Result<(), CliError> {
    let pts = read_points(points)?;
    let path = out.join("truth.csv");
    let mut f = std::fs::File::create(&path)
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))?;
    let _ = writeln!(f, "frame,id,u,v");
    for (k, p) in poses.iter().enumerate() {
        for (id, q) in &pts {
            if let Some(m) = r.motion(&poses[0], p, q) {
                let _ = writeln!(f, "{k},{id},{},{}", m.x, m.y);
            }
        }
    }
    Ok(())
}
