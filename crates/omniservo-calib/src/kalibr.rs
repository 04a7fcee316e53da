//! Kalibr camchain YAML: `camN` entries with `camera_model`, `intrinsics`, `distortion_model`,
//! `distortion_coeffs` and `resolution` [width, height]. Read here: `omni` (intrinsics
//! [ξ fu fv pu pv]) and `pinhole` ([fu fv pu pv], the unified model with ξ = 0), each with
//! `radtan` ([k1 k2 r1 r2], OpenCV's k1 k2 p1 p2) or `none`; `pinhole` + `equidistant`
//! (Kannala–Brandt, [k1 k2 k3 k4]); `ds` ([ξ α fu fv pu pv]) and `eucm` ([α β fu fv pu pv])
//! with `none`. `omni` + `equidistant` is refused. Kalibr's pixel origin is taken to be
//! OpenCV's (the top-left pixel's centre), as in the aslam_cv cameras it calibrates.

use super::opencv::number;
use super::{checked, dimension, unified, Calibration, Camera, Format, ParseError};
use omniservo::{DoubleSphereCamera, EucmCamera, KannalaBrandtCamera};
use yaml_rust2::{Yaml, YamlLoader};

pub fn from_yaml(text: &str, name: Option<&str>) -> Result<Calibration, ParseError> {
    let docs =
        YamlLoader::load_from_str(text).map_err(|e| ParseError::new("yaml", e.to_string()))?;
    let doc = docs
        .into_iter()
        .next()
        .ok_or_else(|| ParseError::new("yaml", "empty document"))?;
    let name = name.unwrap_or("cam0");
    let cam = &doc[name];
    if cam.is_badvalue() {
        let names: Vec<&str> = doc
            .as_hash()
            .map(|h| h.keys().filter_map(Yaml::as_str).collect())
            .unwrap_or_default();
        return Err(ParseError::new(
            name,
            format!("no such camera (the file has {})", names.join(", ")),
        ));
    }
    let text_of = |k: &str| {
        cam[k]
            .as_str()
            .ok_or_else(|| ParseError::new(format!("{name}.{k}"), "missing or not a name"))
    };
    let numbers = |k: &str| -> Result<Vec<f64>, ParseError> {
        let key = format!("{name}.{k}");
        match &cam[k] {
            Yaml::Array(items) => items.iter().map(|x| number(&key, x)).collect(),
            _ => Err(ParseError::new(key, "missing or not a list")),
        }
    };
    let (model, distortion) = (text_of("camera_model")?, text_of("distortion_model")?);
    let intrinsics = numbers("intrinsics")?;
    let size = match numbers("resolution")?[..] {
        [w, h] => (dimension("resolution", w)?, dimension("resolution", h)?),
        ref v => {
            return Err(ParseError::new(
                format!("{name}.resolution"),
                format!("{} values, not [width, height]", v.len()),
            ))
        }
    };
    let (width, height) = size;
    let count = |want: usize| {
        ParseError::new(
            format!("{name}.intrinsics"),
            format!(
                "{} values; Kalibr's {model} model has {want}",
                intrinsics.len()
            ),
        )
    };
    let coeffs = |n: usize, what: &str| -> Result<Vec<f64>, ParseError> {
        let v = numbers("distortion_coeffs")?;
        if v.len() != n {
            return Err(ParseError::new(
                format!("{name}.distortion_coeffs"),
                format!("{} values; {distortion} has {n} ({what})", v.len()),
            ));
        }
        Ok(v)
    };
    let invalid = |e: &str| ParseError::new(format!("{name}.intrinsics"), e);
    let camera = match (model, distortion) {
        ("omni" | "pinhole", "none" | "radtan") => {
            let (xi, k) = match (model, &intrinsics[..]) {
                ("omni", [xi, fu, fv, pu, pv]) => (*xi, [*fu, *fv, *pu, *pv]),
                ("pinhole", [fu, fv, pu, pv]) => (0.0, [*fu, *fv, *pu, *pv]),
                _ => return Err(count(if model == "omni" { 5 } else { 4 })),
            };
            let d = if distortion == "radtan" {
                let v = coeffs(4, "k1 k2 r1 r2")?;
                [v[0], v[1], v[2], v[3]]
            } else {
                [0.0; 4]
            };
            Camera::Unified(checked(unified(xi, k, d, size))?)
        }
        ("pinhole", "equidistant") => {
            let [fx, fy, cx, cy] = intrinsics[..] else {
                return Err(count(4));
            };
            let v = coeffs(4, "k1 k2 k3 k4")?;
            let k = [v[0], v[1], v[2], v[3]];
            let c = KannalaBrandtCamera {
                fx,
                fy,
                cx,
                cy,
                k,
                width,
                height,
            };
            c.validate().map_err(invalid)?;
            Camera::from(c)
        }
        ("ds", "none") => {
            let [xi, alpha, fx, fy, cx, cy] = intrinsics[..] else {
                return Err(count(6));
            };
            let c = DoubleSphereCamera {
                fx,
                fy,
                cx,
                cy,
                xi,
                alpha,
                width,
                height,
            };
            c.validate().map_err(invalid)?;
            Camera::from(c)
        }
        ("eucm", "none") => {
            let [alpha, beta, fx, fy, cx, cy] = intrinsics[..] else {
                return Err(count(6));
            };
            let c = EucmCamera {
                fx,
                fy,
                cx,
                cy,
                alpha,
                beta,
                width,
                height,
            };
            c.validate().map_err(invalid)?;
            Camera::from(c)
        }
        ("omni" | "pinhole" | "ds" | "eucm", _) => {
            return Err(ParseError::new(
                format!("{name}.distortion_model"),
                format!("Kalibr's {model} + {distortion} is not known to this build"),
            ))
        }
        (other, _) => {
            return Err(ParseError::new(
                format!("{name}.camera_model"),
                format!("Kalibr's '{other}' model is not known to this build"),
            ))
        }
    };
    Ok(Calibration {
        format: Format::Kalibr,
        camera,
        name: Some(name.to_string()),
    })
}
