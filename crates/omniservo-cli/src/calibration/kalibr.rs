//! Kalibr camchain YAML: `camN` entries with `camera_model`, `intrinsics`, `distortion_model`,
//! `distortion_coeffs` and `resolution` [width, height]. Read here: `omni` (intrinsics
//! [ξ fu fv pu pv]) and `pinhole` ([fu fv pu pv], the unified model with ξ = 0), each with
//! `radtan` ([k1 k2 r1 r2], OpenCV's k1 k2 p1 p2) or `none`. Kalibr's pixel origin is taken
//! to be OpenCV's (the top-left pixel's centre), as in the aslam_cv cameras it calibrates.

use super::opencv::number;
use super::{dimension, unified, Calibration, Format, Problem};
use yaml_rust2::{Yaml, YamlLoader};

pub(super) fn from_yaml(text: &str, name: Option<&str>) -> Result<Calibration, Problem> {
    let docs = YamlLoader::load_from_str(text).map_err(|e| Problem::new("yaml", e.to_string()))?;
    let doc = docs
        .into_iter()
        .next()
        .ok_or_else(|| Problem::new("yaml", "empty document"))?;
    let name = name.unwrap_or("cam0");
    let cam = &doc[name];
    if cam.is_badvalue() {
        let names: Vec<&str> = doc
            .as_hash()
            .map(|h| h.keys().filter_map(Yaml::as_str).collect())
            .unwrap_or_default();
        return Err(Problem::new(
            name,
            format!("no such camera (the file has {})", names.join(", ")),
        ));
    }
    let text_of = |k: &str| {
        cam[k]
            .as_str()
            .ok_or_else(|| Problem::new(format!("{name}.{k}"), "missing or not a name"))
    };
    let numbers = |k: &str| -> Result<Vec<f64>, Problem> {
        let key = format!("{name}.{k}");
        match &cam[k] {
            Yaml::Array(items) => items.iter().map(|x| number(&key, x)).collect(),
            _ => Err(Problem::new(key, "missing or not a list")),
        }
    };
    let (model, distortion) = (text_of("camera_model")?, text_of("distortion_model")?);
    let intrinsics = numbers("intrinsics")?;
    let (xi, k) = match (model, &intrinsics[..]) {
        ("omni", [xi, fu, fv, pu, pv]) => (*xi, [*fu, *fv, *pu, *pv]),
        ("pinhole", [fu, fv, pu, pv]) => (0.0, [*fu, *fv, *pu, *pv]),
        ("omni" | "pinhole", v) => {
            let want = if model == "omni" { 5 } else { 4 };
            return Err(Problem::new(
                format!("{name}.intrinsics"),
                format!("{} values; Kalibr's {model} model has {want}", v.len()),
            ));
        }
        (other, _) => {
            return Err(Problem::new(
                format!("{name}.camera_model"),
                format!("Kalibr's '{other}' model is not known to this build"),
            ))
        }
    };
    let d = match distortion {
        "none" => [0.0; 4],
        "radtan" => match numbers("distortion_coeffs")?[..] {
            [k1, k2, r1, r2] => [k1, k2, r1, r2],
            ref v => {
                return Err(Problem::new(
                    format!("{name}.distortion_coeffs"),
                    format!("{} values; radtan has 4 (k1 k2 r1 r2)", v.len()),
                ))
            }
        },
        other => {
            return Err(Problem::new(
                format!("{name}.distortion_model"),
                format!("Kalibr's {model} + {other} is not known to this build"),
            ))
        }
    };
    let size = match numbers("resolution")?[..] {
        [w, h] => (dimension("resolution", w)?, dimension("resolution", h)?),
        ref v => {
            return Err(Problem::new(
                format!("{name}.resolution"),
                format!("{} values, not [width, height]", v.len()),
            ))
        }
    };
    Ok(Calibration {
        format: Format::Kalibr,
        camera: unified(xi, k, d, size),
        name: Some(name.to_string()),
    })
}
