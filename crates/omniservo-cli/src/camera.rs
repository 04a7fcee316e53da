//! `omniservo camera FILE`: what a calibration file says (model, parameters, image size,
//! field of view), and its maps: pixels to unit rays and bearings, rays to pixels. Users check
//! an import with it.

use crate::args::CameraArgs;
use crate::error::CliError;
use nalgebra::{Point2, Vector3};
use omniservo::camera::{ImageAxes, Mounted};
use omniservo::{Bearing, CameraModel, UnifiedCamera};
use omniservo_calib::{self as calibration, Calibration, Camera};
use std::fmt::Write as _;
use std::path::Path;

pub fn run(a: &CameraArgs) -> Result<(), CliError> {
    let cal = calibration::load_named(&a.file, a.camera_name.as_deref())
        .map_err(|e| CliError::bad(e.to_string()))?;
    let optical = cal.camera.with_axes(ImageAxes::default());
    let out = match (&a.pixels, &a.rays) {
        (Some(csv), _) => pixels_to_rays(&optical, &cal.camera, csv)?,
        (None, Some(csv)) => rays_to_pixels(&optical, csv)?,
        (None, None) => describe(&a.file, &cal),
    };
    crate::outln!("{}", out.trim_end());
    Ok(())
}

/// The model, its parameters, the image and the field of view, one line each.
fn describe(file: &Path, cal: &Calibration) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "file: {}", file.display());
    let _ = writeln!(s, "format: {}", cal.format.describe());
    if let Some(name) = &cal.name {
        let _ = writeln!(s, "camera: {name}");
    }
    let (w, h) = cal.camera.size();
    let centre =
        |cx: f64, cy: f64| format!("cx, cy: {cx}, {cy} px (the top-left pixel's centre is 0, 0)");
    match &cal.camera {
        Camera::Unified(c) => {
            let d = &c.distortion;
            let model = if c.xi == 0.0 {
                "pinhole (unified, ξ = 0)"
            } else {
                "unified (Mei)"
            };
            let _ = writeln!(s, "model: {model}, radial-tangential distortion");
            let _ = writeln!(s, "image: {w} × {h} pixels");
            let _ = writeln!(s, "xi: {}", c.xi);
            let _ = writeln!(s, "fx, fy: {}, {} px", c.gamma_u, c.gamma_v);
            let _ = writeln!(s, "{}", centre(c.u0, c.v0));
            let _ = writeln!(
                s,
                "distortion k1 k2 p1 p2: {} {} {} {}",
                d.k1, d.k2, d.p1, d.p2
            );
        }
        Camera::DoubleSphere(Mounted { camera: c, .. }) => {
            let _ = writeln!(s, "model: double sphere (Usenko et al. 2018)");
            let _ = writeln!(s, "image: {w} × {h} pixels");
            let _ = writeln!(s, "xi, alpha: {}, {}", c.xi, c.alpha);
            let _ = writeln!(s, "fx, fy: {}, {} px", c.fx, c.fy);
            let _ = writeln!(s, "{}", centre(c.cx, c.cy));
        }
        Camera::Scaramuzza(m) => {
            let c = &m.camera;
            let _ = writeln!(s, "model: Scaramuzza's polynomial (OCamCalib)");
            let _ = writeln!(s, "image: {w} × {h} pixels");
            let join = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(" ");
            let _ = writeln!(s, "polynomial: {}", join(&c.pol));
            let _ = writeln!(s, "inverse polynomial: {} coefficients", c.invpol.len());
            let _ = writeln!(s, "affine c d e: {} {} {}", c.c, c.d, c.e);
            let _ = writeln!(
                s,
                "{} (OCamCalib's row, column: {}, {})",
                centre(c.centre_col, c.centre_row),
                c.centre_row,
                c.centre_col
            );
        }
        Camera::KannalaBrandt(Mounted { camera: c, .. }) => {
            let _ = writeln!(s, "model: Kannala–Brandt (KB4, equidistant)");
            let _ = writeln!(s, "image: {w} × {h} pixels");
            let [k1, k2, k3, k4] = c.k;
            let _ = writeln!(s, "k1 k2 k3 k4: {k1} {k2} {k3} {k4}");
            let _ = writeln!(s, "fx, fy: {}, {} px", c.fx, c.fy);
            let _ = writeln!(s, "{}", centre(c.cx, c.cy));
        }
        Camera::Eucm(Mounted { camera: c, .. }) => {
            let _ = writeln!(s, "model: extended unified (EUCM, Khomutenko et al. 2016)");
            let _ = writeln!(s, "image: {w} × {h} pixels");
            let _ = writeln!(s, "alpha, beta: {}, {}", c.alpha, c.beta);
            let _ = writeln!(s, "fx, fy: {}, {} px", c.fx, c.fy);
            let _ = writeln!(s, "{}", centre(c.cx, c.cy));
        }
    }
    let _ = writeln!(s, "mount: {}", mount(&cal.camera));
    let fov = field_of_view(&cal.camera, (w, h));
    let _ = writeln!(
        s,
        "field of view: {:.1} % of the pixels seen, up to {:.1}° from the optical axis, elevations {:.1}° to {:.1}°",
        100.0 * fov.seen,
        fov.off_axis.to_degrees(),
        fov.elevation.0.to_degrees(),
        fov.elevation.1.to_degrees()
    );
    s
}

/// How the image sits on the robot, in words.
fn mount(camera: &Camera) -> String {
    let identity = "image u along the robot's right, v along its forward axis, optical axis up";
    let axes = camera.axes();
    if axes == ImageAxes::default() {
        return identity.to_string();
    }
    format!(
        "the image turned by {}° (counter-clockwise seen from above){}, optical axis up",
        axes.rotation.to_degrees(),
        if axes.mirrored { " and mirrored" } else { "" }
    )
}

/// What the pixels of an image see: the fraction with a ray, the largest angle from the
/// optical axis, the elevation range.
struct FieldOfView {
    seen: f64,
    off_axis: f64,
    elevation: (f64, f64),
}

/// Every second pixel of the image through the model.
fn field_of_view(p: &dyn CameraModel, (width, height): (u32, u32)) -> FieldOfView {
    let (mut n, mut seen, mut off, mut lo, mut hi) = (0u64, 0u64, 0.0f64, f64::MAX, f64::MIN);
    for v in (0..height).step_by(2) {
        for u in (0..width).step_by(2) {
            n += 1;
            if let Some(r) = p.unproject(&Point2::new(f64::from(u), f64::from(v))) {
                seen += 1;
                off = off.max(r.z.clamp(-1.0, 1.0).acos());
                let e = UnifiedCamera::elevation(&r);
                (lo, hi) = (lo.min(e), hi.max(e));
            }
        }
    }
    FieldOfView {
        seen: seen as f64 / n.max(1) as f64,
        off_axis: off,
        elevation: if seen > 0 {
            (lo, hi)
        } else {
            (f64::NAN, f64::NAN)
        },
    }
}

/// `u,v,x,y,z,theta` per pixel of `csv` (columns u, v): the unit ray of `p` in the optical
/// frame (x along u, y along v, z along the optical axis; with the identity mount the robot's
/// frame) and its bearing in the robot frame through the mounted `robot`, radians; empty
/// where the pixel sees nothing.
fn pixels_to_rays(
    p: &dyn CameraModel,
    robot: &dyn CameraModel,
    csv: &Path,
) -> Result<String, CliError> {
    let rows = read_columns(csv, &["u", "v"])?;
    let mut s = String::from("u,v,x,y,z,theta\n");
    for r in rows {
        let (u, v) = (r[0], r[1]);
        let px = Point2::new(u, v);
        match (p.unproject(&px), robot.unproject(&px)) {
            (Some(ray), Some(mounted)) => {
                let theta = Bearing::from_ray(&mounted).radians();
                let _ = writeln!(s, "{u},{v},{},{},{},{theta}", ray.x, ray.y, ray.z);
            }
            _ => {
                let _ = writeln!(s, "{u},{v},,,,");
            }
        }
    }
    Ok(s)
}

/// `x,y,z,u,v` per ray of `csv` (columns x, y, z, optical frame; any length): the pixel it
/// lands on, empty where the ray is not seen.
fn rays_to_pixels(p: &dyn CameraModel, csv: &Path) -> Result<String, CliError> {
    let rows = read_columns(csv, &["x", "y", "z"])?;
    let mut s = String::from("x,y,z,u,v\n");
    for r in rows {
        let ray = Vector3::new(r[0], r[1], r[2]);
        match p.project(&ray) {
            Some(px) => {
                let _ = writeln!(s, "{},{},{},{},{}", r[0], r[1], r[2], px.x, px.y);
            }
            None => {
                let _ = writeln!(s, "{},{},{},,", r[0], r[1], r[2]);
            }
        }
    }
    Ok(s)
}

/// The columns `names` of a CSV with a header (any order, other columns ignored), every value
/// a finite number; errors name the file, the line and the column.
fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::bad(format!("{}: {e}", path.display())))?;
    let bad = |what: String| CliError::bad(format!("{}: {what}", path.display()));
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
    let columns: Vec<usize> = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h.eq_ignore_ascii_case(n))
                .ok_or_else(|| {
                    bad(format!(
                        "no column '{n}' (the header needs {})",
                        names.join(", ")
                    ))
                })
        })
        .collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line());
        let row = columns
            .iter()
            .zip(names)
            .map(|(&i, n)| {
                let cell = record.get(i).unwrap_or("");
                cell.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        bad(format!(
                            "line {line}, column '{n}': '{cell}' is not a finite number"
                        ))
                    })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    Ok(rows)
}
