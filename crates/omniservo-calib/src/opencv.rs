//! OpenCV `cv::omnidir` calibrations as `cv::FileStorage` writes them: YAML (`%YAML:1.0` of
//! OpenCV 3 and 4, `%YAML 1.2` of OpenCV 5, `!!opencv-matrix` mappings) or XML
//! (`type_id="opencv-matrix"`). Keys `camera_matrix` or `K`, `distortion_coefficients` or
//! `D` (k1 k2 p1 p2), `xi` (a scalar or a 1×1 matrix), `image_width`, `image_height`.

use super::{
    check, dimension, unified, Calibration as Any, Format, ParseError,
    UnifiedCalibration as Calibration,
};
use yaml_rust2::{Yaml, YamlLoader};

/// The matrices and scalars of a file, whatever its syntax.
trait Storage {
    /// A matrix's rows, columns and data, or a scalar as 1×1; `None` if the key is absent.
    fn matrix(&self, key: &str) -> Result<Option<(usize, usize, Vec<f64>)>, ParseError>;
}

/// The first of `keys` present.
fn matrix_of(
    s: &dyn Storage,
    keys: &[&str],
) -> Result<(String, usize, usize, Vec<f64>), ParseError> {
    for key in keys {
        if let Some((r, c, data)) = s.matrix(key)? {
            return Ok((key.to_string(), r, c, data));
        }
    }
    Err(ParseError::new(keys.join(" or "), "missing"))
}

fn read(s: &dyn Storage, format: Format) -> Result<Calibration, ParseError> {
    let (key, rows, cols, k) = matrix_of(s, &["camera_matrix", "K"])?;
    if (rows, cols) != (3, 3) {
        return Err(ParseError::new(key, format!("{rows}×{cols}, not 3×3")));
    }
    if k[1] != 0.0 {
        return Err(ParseError::new(
            key,
            format!(
                "skew K[0][1] = {} is not supported (the model has none)",
                k[1]
            ),
        ));
    }
    let (dkey, _, _, d) = matrix_of(s, &["distortion_coefficients", "D"])?;
    let [k1, k2, p1, p2] = d[..] else {
        return Err(ParseError::new(
            dkey,
            format!(
                "{} values; cv::omnidir's model takes 4 (k1 k2 p1 p2)",
                d.len()
            ),
        ));
    };
    let xi = match s.matrix("xi")? {
        Some((_, _, xi)) if xi.len() == 1 => xi[0],
        Some((_, _, xi)) => {
            return Err(ParseError::new(
                "xi",
                format!("{} values, not one", xi.len()),
            ))
        }
        None => {
            return Err(ParseError::new(
                "xi",
                "missing: not a cv::omnidir calibration (a pinhole or fisheye one?)",
            ))
        }
    };
    let size = |key: &str| -> Result<u32, ParseError> {
        let (_, _, _, v) = matrix_of(s, &[key])?;
        dimension(key, v[0])
    };
    let camera = unified(
        xi,
        [k[0], k[4], k[2], k[5]],
        [k1, k2, p1, p2],
        (size("image_width")?, size("image_height")?),
    );
    Ok(Calibration {
        format,
        camera,
        name: None,
    })
}

/// A `cv::FileStorage` YAML file's camera.
pub fn from_yaml(text: &str) -> Result<Any, ParseError> {
    let c = unified_from_yaml(text)?;
    check(&c.camera)?;
    Ok(c.into())
}

/// A `cv::FileStorage` XML file's camera.
pub fn from_xml(text: &str) -> Result<Any, ParseError> {
    let c = unified_from_xml(text)?;
    check(&c.camera)?;
    Ok(c.into())
}

pub(super) fn unified_from_yaml(text: &str) -> Result<Calibration, ParseError> {
    // OpenCV 3 and 4 write "%YAML:1.0", which no YAML parser accepts; the directive line
    // carries nothing we need.
    let body = match text.trim_start().strip_prefix("%YAML") {
        Some(rest) => rest.split_once('\n').map_or("", |(_, b)| b),
        None => text,
    };
    let docs =
        YamlLoader::load_from_str(body).map_err(|e| ParseError::new("yaml", e.to_string()))?;
    let doc = docs
        .into_iter()
        .next()
        .ok_or_else(|| ParseError::new("yaml", "empty document"))?;
    read(&YamlStorage(doc), Format::OpenCvYaml)
}

struct YamlStorage(Yaml);

/// A YAML number (OpenCV writes "0." for zero, which YAML reads as a real; `.nan` and `.inf`
/// are numbers here, refused later as not finite).
pub(super) fn number(key: &str, v: &Yaml) -> Result<f64, ParseError> {
    match v {
        Yaml::Real(s) => v
            .as_f64()
            .ok_or_else(|| ParseError::new(key, format!("'{s}' is not a number"))),
        Yaml::Integer(i) => Ok(*i as f64),
        other => Err(ParseError::new(key, format!("{other:?} is not a number"))),
    }
}

impl Storage for YamlStorage {
    fn matrix(&self, key: &str) -> Result<Option<(usize, usize, Vec<f64>)>, ParseError> {
        let v = &self.0[key];
        match v {
            Yaml::BadValue => Ok(None),
            Yaml::Hash(_) => {
                let count = |k: &str| match &v[k] {
                    Yaml::Integer(n) if *n >= 0 => Ok(*n as usize),
                    _ => Err(ParseError::new(
                        format!("{key}.{k}"),
                        "missing or not a count",
                    )),
                };
                let (rows, cols) = (count("rows")?, count("cols")?);
                let Yaml::Array(items) = &v["data"] else {
                    return Err(ParseError::new(
                        format!("{key}.data"),
                        "missing or not a list",
                    ));
                };
                let data = items
                    .iter()
                    .map(|x| number(&format!("{key}.data"), x))
                    .collect::<Result<Vec<f64>, _>>()?;
                if data.len() != rows * cols {
                    return Err(ParseError::new(
                        format!("{key}.data"),
                        format!("{} values for {rows}×{cols}", data.len()),
                    ));
                }
                Ok(Some((rows, cols, data)))
            }
            scalar => Ok(Some((1, 1, vec![number(key, scalar)?]))),
        }
    }
}

pub(super) fn unified_from_xml(text: &str) -> Result<Calibration, ParseError> {
    let doc =
        roxmltree::Document::parse(text).map_err(|e| ParseError::new("xml", e.to_string()))?;
    read(&XmlStorage(&doc), Format::OpenCvXml)
}

struct XmlStorage<'a>(&'a roxmltree::Document<'a>);

impl Storage for XmlStorage<'_> {
    fn matrix(&self, key: &str) -> Result<Option<(usize, usize, Vec<f64>)>, ParseError> {
        let root = self.0.root_element();
        let Some(node) = root.children().find(|n| n.has_tag_name(key)) else {
            return Ok(None);
        };
        let child = |k: &str| node.children().find(|n| n.has_tag_name(k));
        let numbers = |key: &str, text: Option<&str>| -> Result<Vec<f64>, ParseError> {
            text.unwrap_or("")
                .split_whitespace()
                .map(|t| {
                    t.parse::<f64>()
                        .map_err(|_| ParseError::new(key, format!("'{t}' is not a number")))
                })
                .collect()
        };
        let Some(data) = child("data") else {
            let v = numbers(key, node.text())?;
            return match v[..] {
                [x] => Ok(Some((1, 1, vec![x]))),
                _ => Err(ParseError::new(key, format!("{} values, not one", v.len()))),
            };
        };
        let count = |k: &str| -> Result<usize, ParseError> {
            child(k)
                .and_then(|n| n.text())
                .and_then(|t| t.trim().parse().ok())
                .ok_or_else(|| ParseError::new(format!("{key}.{k}"), "missing or not a count"))
        };
        let (rows, cols) = (count("rows")?, count("cols")?);
        let values = numbers(&format!("{key}.data"), data.text())?;
        if values.len() != rows * cols {
            return Err(ParseError::new(
                format!("{key}.data"),
                format!("{} values for {rows}×{cols}", values.len()),
            ));
        }
        Ok(Some((rows, cols, values)))
    }
}
