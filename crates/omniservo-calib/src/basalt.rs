//! Basalt's calibration JSON (`basalt_calibrate`, cereal's `value0` object): per camera a
//! `camera_type` with its `intrinsics`, and a `resolution` [width, height]. The double sphere
//! (`ds`), extended unified (`eucm`), unified (`ucm`: EUCM with β = 1, Khomutenko et al.'s
//! own reduction) and Kannala–Brandt (`kb4`) models are read; others (`pinhole`, …) are
//! refused naming the model. Pixel (0, 0) is taken to be the top-left pixel's centre, as in
//! OpenCV and Kalibr.

use super::{dimension, Calibration, Camera, Format, ParseError};
use omniservo::{DoubleSphereCamera, EucmCamera, KannalaBrandtCamera};
use serde_json::Value;

/// The camera `camera_name` (`camN` or `N`; camera 0 unless given) of a Basalt file.
pub fn from_json(text: &str, camera_name: Option<&str>) -> Result<Calibration, ParseError> {
    let v: Value = serde_json::from_str(text)
        .map_err(|e| ParseError::new("file", format!("not JSON: {e}")))?;
    let root = v
        .get("value0")
        .ok_or_else(|| ParseError::new("value0", "missing: JSON, but not a Basalt calibration"))?;
    let cams = root
        .get("intrinsics")
        .and_then(Value::as_array)
        .ok_or_else(|| ParseError::new("value0.intrinsics", "missing or not a list"))?;
    let index = match camera_name {
        None => 0,
        Some(n) => n
            .strip_prefix("cam")
            .unwrap_or(n)
            .parse::<usize>()
            .map_err(|_| ParseError::new("camera name", format!("'{n}' is not camN or N")))?,
    };
    let key = format!("value0.intrinsics[{index}]");
    let cam = cams.get(index).ok_or_else(|| {
        ParseError::new(
            &key,
            format!("no such camera (the file has {})", cams.len()),
        )
    })?;
    let kind = cam
        .get("camera_type")
        .and_then(Value::as_str)
        .ok_or_else(|| ParseError::new(format!("{key}.camera_type"), "missing"))?;
    if !MODELS.contains(&kind) {
        return Err(unknown_model(&key, kind));
    }
    let params = cam
        .get("intrinsics")
        .ok_or_else(|| ParseError::new(format!("{key}.intrinsics"), "missing"))?;
    let num = |name: &str| -> Result<f64, ParseError> {
        let k = format!("{key}.intrinsics.{name}");
        let x = params
            .get(name)
            .ok_or_else(|| ParseError::new(&k, "missing"))?
            .as_f64()
            .ok_or_else(|| ParseError::new(&k, "not a number"))?;
        x.is_finite()
            .then_some(x)
            .ok_or_else(|| ParseError::new(&k, format!("{x} is not a finite number")))
    };
    let (width, height) = resolution(root, index)?;
    let (fx, fy, cx, cy) = (num("fx")?, num("fy")?, num("cx")?, num("cy")?);
    let camera = match kind {
        "ds" => Camera::from(DoubleSphereCamera {
            fx,
            fy,
            cx,
            cy,
            xi: num("xi")?,
            alpha: num("alpha")?,
            width,
            height,
        }),
        "eucm" => Camera::from(EucmCamera {
            fx,
            fy,
            cx,
            cy,
            alpha: num("alpha")?,
            beta: num("beta")?,
            width,
            height,
        }),
        "ucm" => Camera::from(EucmCamera {
            fx,
            fy,
            cx,
            cy,
            alpha: num("alpha")?,
            beta: 1.0,
            width,
            height,
        }),
        "kb4" => Camera::from(KannalaBrandtCamera {
            fx,
            fy,
            cx,
            cy,
            k: [num("k1")?, num("k2")?, num("k3")?, num("k4")?],
            width,
            height,
        }),
        other => return Err(unknown_model(&key, other)),
    };
    camera
        .validate()
        .map_err(|e| ParseError::new(format!("{key}.intrinsics"), e))?;
    Ok(Calibration {
        format: Format::Basalt,
        camera,
        name: Some(format!("cam{index}")),
    })
}

/// `value0.resolution[index]` as (width, height).
/// The models read: double sphere, extended unified, unified, Kannala–Brandt.
const MODELS: [&str; 4] = ["ds", "eucm", "ucm", "kb4"];

/// A model refused by name, before its numbers are read.
fn unknown_model(key: &str, model: &str) -> ParseError {
    ParseError::new(
        format!("{key}.camera_type"),
        format!("Basalt's '{model}' model is not known to this build (ds, eucm, ucm and kb4 are)"),
    )
}

fn resolution(root: &Value, index: usize) -> Result<(u32, u32), ParseError> {
    let key = format!("value0.resolution[{index}]");
    let pair = root
        .get("resolution")
        .and_then(|r| r.get(index))
        .and_then(Value::as_array)
        .filter(|a| a.len() == 2)
        .ok_or_else(|| ParseError::new(&key, "missing or not [width, height]"))?;
    let at = |k: usize| {
        let v = pair[k].as_f64().unwrap_or(f64::NAN);
        dimension(&key, v)
    };
    Ok((at(0)?, at(1)?))
}
