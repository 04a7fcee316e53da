//! Reading and writing the route directory.

use crate::{LegFeature, Route, RouteFile, RouteFileError, ROUTE_VERSION};
use nalgebra::Point2;
use omniservo::Pose2;
use std::path::Path;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RouteFileError + '_ {
    move |source| RouteFileError::Io {
        path: path.into(),
        source,
    }
}

fn parse(path: &Path, message: impl ToString) -> RouteFileError {
    RouteFileError::Parse {
        path: path.into(),
        message: message.to_string(),
    }
}

fn invalid(path: &Path, message: String) -> RouteFileError {
    RouteFileError::Invalid {
        path: path.into(),
        message,
    }
}

impl Route {
    /// Writes the route into `dir` (created if missing).
    pub fn save(&self, dir: &Path) -> Result<(), RouteFileError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let json = dir.join("route.json");
        let text = serde_json::to_string_pretty(&self.file).map_err(|e| parse(&json, e))?;
        std::fs::write(&json, text + "\n").map_err(io(&json))?;
        for (key, image) in self.file.key_images.iter().zip(&self.key_images) {
            let path = dir.join(&key.image);
            image
                .save(&path)
                .map_err(|e| invalid(&path, format!("cannot write: {e}")))?;
        }
        for (leg, features) in self.file.legs.iter().zip(&self.legs) {
            let path = dir.join(&leg.features_file);
            let mut out = String::from("id,u_from,v_from,u_to,v_to\n");
            for (id, f) in features.iter().enumerate() {
                out += &format!("{id},{},{},{},{}\n", f.from.x, f.from.y, f.to.x, f.to.y);
            }
            std::fs::write(&path, out).map_err(io(&path))?;
        }
        write_poses(&dir.join("odometry.csv"), &self.odometry)?;
        if let Some(taught) = &self.taught {
            write_poses(&dir.join("taught.csv"), taught)?;
        }
        Ok(())
    }

    /// Reads a route directory; a version other than this build's is refused in one line
    /// naming it, before anything else is read.
    pub fn load(dir: &Path) -> Result<Self, RouteFileError> {
        let json = dir.join("route.json");
        let text = std::fs::read_to_string(&json).map_err(io(&json))?;
        let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| parse(&json, e))?;
        let found = value.get("version").and_then(|v| v.as_u64());
        match found {
            Some(v) if v == u64::from(ROUTE_VERSION) => {}
            Some(v) => {
                return Err(RouteFileError::Version {
                    path: json,
                    found: v.try_into().unwrap_or(u32::MAX),
                })
            }
            None => return Err(parse(&json, "no \"version\"")),
        }
        let mut file: RouteFile = serde_json::from_value(value).map_err(|e| parse(&json, e))?;
        file.camera
            .resolve(Some(dir))
            .map_err(|e| invalid(&json, e.to_string()))?;
        check_shape(&file, &json)?;
        let want = &file.camera.camera();
        let want = want.size();
        let mut key_images = Vec::new();
        for key in &file.key_images {
            let path = dir.join(&key.image);
            let image = image::open(&path)
                .map_err(|e| invalid(&path, format!("cannot read: {e}")))?
                .into_luma8();
            if image.dimensions() != want {
                let got = image.dimensions();
                return Err(invalid(
                    &path,
                    format!("{got:?} pixels, the camera's are {want:?}"),
                ));
            }
            key_images.push(image);
        }
        let legs = (file.legs.iter())
            .map(|leg| read_features(&dir.join(&leg.features_file)))
            .collect::<Result<Vec<_>, _>>()?;
        let odometry = read_poses(&dir.join("odometry.csv"))?;
        let taught_path = dir.join("taught.csv");
        let taught = taught_path
            .exists()
            .then(|| read_poses(&taught_path))
            .transpose()?;
        Ok(Self {
            file,
            key_images,
            legs,
            odometry,
            taught,
        })
    }
}

/// Key images numbered in order, at least two, legs joining each to the next.
fn check_shape(file: &RouteFile, json: &Path) -> Result<(), RouteFileError> {
    let n = file.key_images.len();
    if n < 2 {
        return Err(invalid(
            json,
            format!("{n} key images: a route needs two or more"),
        ));
    }
    if let Some(k) = (file.key_images.iter().enumerate()).find(|(i, k)| k.index != *i) {
        return Err(invalid(
            json,
            format!("key_images[{}] has index {}", k.0, k.1.index),
        ));
    }
    let joined = file.legs.len() + 1 == n
        && (file.legs.iter().enumerate()).all(|(i, l)| l.from == i && l.to == i + 1);
    if !joined {
        return Err(invalid(
            json,
            "legs must join each key image to the next".into(),
        ));
    }
    Ok(())
}

fn write_poses(path: &Path, poses: &[(f64, Pose2)]) -> Result<(), RouteFileError> {
    let mut out = String::from("t,x,y,phi\n");
    for (t, p) in poses {
        out += &format!("{t},{},{},{}\n", p.x, p.y, p.phi);
    }
    std::fs::write(path, out).map_err(io(path))
}

/// The rows of a CSV of numbers with the given header, every value finite.
fn read_numbers<const N: usize>(
    path: &Path,
    header: [&str; N],
) -> Result<Vec<[f64; N]>, RouteFileError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| parse(path, e))?;
    let head = reader.headers().map_err(|e| parse(path, e))?.clone();
    if head.iter().ne(header.iter().copied()) {
        return Err(parse(
            path,
            format!("the header must be {}", header.join(",")),
        ));
    }
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| parse(path, e))?;
        let mut row = [0.0; N];
        for (k, cell) in row.iter_mut().enumerate() {
            *cell = (record.get(k).and_then(|v| v.parse::<f64>().ok()))
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    parse(
                        path,
                        format!("line {}: {} is not a finite number", line + 2, header[k]),
                    )
                })?;
        }
        rows.push(row);
    }
    Ok(rows)
}

fn read_poses(path: &Path) -> Result<Vec<(f64, Pose2)>, RouteFileError> {
    let rows = read_numbers(path, ["t", "x", "y", "phi"])?;
    Ok(rows
        .iter()
        .map(|r| (r[0], Pose2::new(r[1], r[2], r[3])))
        .collect())
}

fn read_features(path: &Path) -> Result<Vec<LegFeature>, RouteFileError> {
    let rows = read_numbers(path, ["id", "u_from", "v_from", "u_to", "v_to"])?;
    if let Some((k, _)) = rows.iter().enumerate().find(|(k, r)| r[0] != *k as f64) {
        return Err(parse(
            path,
            format!("line {}: ids must count from 0", k + 2),
        ));
    }
    Ok(rows
        .iter()
        .map(|r| LegFeature {
            from: Point2::new(r[1], r[2]),
            to: Point2::new(r[3], r[4]),
        })
        .collect())
}
