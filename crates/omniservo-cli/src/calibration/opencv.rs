//! OpenCV `cv::omnidir` calibrations as `cv::FileStorage` writes them: YAML (`%YAML:1.0` of
//! OpenCV 3 and 4, `%YAML 1.2` of OpenCV 5, `!!opencv-matrix` mappings) or XML
//! (`type_id="opencv-matrix"`). Keys `camera_matrix` or `K`, `distortion_coefficients` or
//! `D` (k1 k2 p1 p2), `xi` (a scalar or a 1×1 matrix), `image_width`, `image_height`.

use super::{dimension, unified, Format, Problem, UnifiedCalibration as Calibration};
use yaml_rust2::{Yaml, YamlLoader};

/// The matrices and scalars of a file, whatever its syntax.
trait Storage {
    /// A matrix's rows, columns and data, or a scalar as 1×1; `None` if the key is absent.
    fn matrix(&self, key: &str) -> Result<Option<(usize, usize, Vec<f64>)>, Problem>;
}

/// The first of `keys` present.
fn matrix_of(s: &dyn Storage, keys: &[&str]) -> Result<(String, usize, usize, Vec<f64>), Problem> {
    for key in keys {
        if let Some((r, c, data)) = s.matrix(key)? {
            return Ok((key.to_string(), r, c, data));
        }
    }
    Err(Problem::new(keys.join(" or "), "missing"))
}

fn read(s: &dyn Storage, format: Format) -> Result<Calibration, Problem> {
    let (key, rows, cols, k) = matrix_of(s, &["camera_matrix", "K"])?;
    if (rows, cols) != (3, 3) {
        return Err(Problem::new(key, format!("{rows}×{cols}, not 3×3")));
    }
    if k[1] != 0.0 {
        return Err(Problem::new(
            key,
            format!(
                "skew K[0][1] = {} is not supported (the model has none)",
                k[1]
            ),
        ));
    }
    let (dkey, _, _, d) = matrix_of(s, &["distortion_coefficients", "D"])?;
    let [k1, k2, p1, p2] = d[..] else {
        return Err(Problem::new(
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
            return Err(Problem::new("xi", format!("{} values, not one", xi.len())))
        }
        None => {
            return Err(Problem::new(
                "xi",
                "missing: not a cv::omnidir calibration (a pinhole or fisheye one?)",
            ))
        }
    };
    let size = |key: &str| -> Result<u32, Problem> {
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

/// A `cv::FileStorage` YAML file.
pub(super) fn from_yaml(text: &str) -> Result<Calibration, Problem> {
    // OpenCV 3 and 4 write "%YAML:1.0", which no YAML parser accepts; the directive line
    // carries nothing we need.
    let body = match text.trim_start().strip_prefix("%YAML") {
        Some(rest) => rest.split_once('\n').map_or("", |(_, b)| b),
        None => text,
    };
    let docs = YamlLoader::load_from_str(body).map_err(|e| Problem::new("yaml", e.to_string()))?;
    let doc = docs
        .into_iter()
        .next()
        .ok_or_else(|| Problem::new("yaml", "empty document"))?;
    read(&YamlStorage(doc), Format::OpenCvYaml)
}

struct YamlStorage(Yaml);

/// A YAML number (OpenCV writes "0." for zero, which YAML reads as a real; `.nan` and `.inf`
/// are numbers here, refused later as not finite).
pub(super) fn number(key: &str, v: &Yaml) -> Result<f64, Problem> {
    match v {
        Yaml::Real(s) => v
            .as_f64()
            .ok_or_else(|| Problem::new(key, format!("'{s}' is not a number"))),
        Yaml::Integer(i) => Ok(*i as f64),
        other => Err(Problem::new(key, format!("{other:?} is not a number"))),
    }
}

impl Storage for YamlStorage {
    fn matrix(&self, key: &str) -> Result<Option<(usize, usize, Vec<f64>)>, Problem> {
        let v = &self.0[key];
        match v {
            Yaml::BadValue => Ok(None),
            Yaml::Hash(_) => {
                let count = |k: &str| match &v[k] {
                    Yaml::Integer(n) if *n >= 0 => Ok(*n as usize),
                    _ => Err(Problem::new(format!("{key}.{k}"), "missing or not a count")),
                };
                let (rows, cols) = (count("rows")?, count("cols")?);
                let Yaml::Array(items) = &v["data"] else {
                    return Err(Problem::new(format!("{key}.data"), "missing or not a list"));
                };
                let data = items
                    .iter()
                    .map(|x| number(&format!("{key}.data"), x))
                    .collect::<Result<Vec<f64>, _>>()?;
                if data.len() != rows * cols {
                    return Err(Problem::new(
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

/// A `cv::FileStorage` XML file.
pub(super) fn from_xml(text: &str) -> Result<Calibration, Problem> {
    let doc = roxmltree::Document::parse(text).map_err(|e| Problem::new("xml", e.to_string()))?;
    read(&XmlStorage(&doc), Format::OpenCvXml)
}

struct XmlStorage<'a>(&'a roxmltree::Document<'a>);

impl Storage for XmlStorage<'_> {
    fn matrix(&self, key: &str) -> Result<Option<(usize, usize, Vec<f64>)>, Problem> {
        let root = self.0.root_element();
        let Some(node) = root.children().find(|n| n.has_tag_name(key)) else {
            return Ok(None);
        };
        let child = |k: &str| node.children().find(|n| n.has_tag_name(k));
        let numbers = |key: &str, text: Option<&str>| -> Result<Vec<f64>, Problem> {
            text.unwrap_or("")
                .split_whitespace()
                .map(|t| {
                    t.parse::<f64>()
                        .map_err(|_| Problem::new(key, format!("'{t}' is not a number")))
                })
                .collect()
        };
        let Some(data) = child("data") else {
            let v = numbers(key, node.text())?;
            return match v[..] {
                [x] => Ok(Some((1, 1, vec![x]))),
                _ => Err(Problem::new(key, format!("{} values, not one", v.len()))),
            };
        };
        let count = |k: &str| -> Result<usize, Problem> {
            child(k)
                .and_then(|n| n.text())
                .and_then(|t| t.trim().parse().ok())
                .ok_or_else(|| Problem::new(format!("{key}.{k}"), "missing or not a count"))
        };
        let (rows, cols) = (count("rows")?, count("cols")?);
        let values = numbers(&format!("{key}.data"), data.text())?;
        if values.len() != rows * cols {
            return Err(Problem::new(
                format!("{key}.data"),
                format!("{} values for {rows}×{cols}", values.len()),
            ));
        }
        Ok(Some((rows, cols, values)))
    }
}
