//! OCamCalib's `calib_results.txt` (the MATLAB toolbox's `export_data`): five lines of numbers
//! under `#` comments — the direct polynomial (its length first), the inverse polynomial (its
//! length first), the centre as row and column (0-based, the C convention the file states),
//! the affine parameters c d e, and the image size as height then width.

use super::{Calibration, Camera, Format, ParseError};
use omniservo::ScaramuzzaCamera;

pub fn from_text(text: &str) -> Result<Calibration, ParseError> {
    let lines: Vec<Vec<&str>> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| l.split_whitespace().collect())
        .collect();
    let names = [
        "polynomial",
        "inverse polynomial",
        "centre",
        "affine",
        "image size",
    ];
    if lines.len() != names.len() {
        return Err(ParseError::new(
            "file",
            format!(
                "{} lines of numbers, OCamCalib writes 5 ({})",
                lines.len(),
                names.join(", ")
            ),
        ));
    }
    let numbers = |k: usize| -> Result<Vec<f64>, ParseError> {
        lines[k]
            .iter()
            .map(|w| {
                w.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        ParseError::new(names[k], format!("'{w}' is not a finite number"))
                    })
            })
            .collect()
    };
    let counted = |k: usize| -> Result<Vec<f64>, ParseError> {
        let v = numbers(k)?;
        let (n, rest) = v
            .split_first()
            .ok_or_else(|| ParseError::new(names[k], "empty"))?;
        if n.fract() != 0.0 || *n as usize != rest.len() || rest.is_empty() {
            return Err(ParseError::new(
                names[k],
                format!("says {n} coefficients and has {}", rest.len()),
            ));
        }
        Ok(rest.to_vec())
    };
    let exactly = |k: usize, count: usize| -> Result<Vec<f64>, ParseError> {
        let v = numbers(k)?;
        if v.len() != count {
            return Err(ParseError::new(
                names[k],
                format!("{} values, expected {count}", v.len()),
            ));
        }
        Ok(v)
    };
    let (pol, invpol) = (counted(0)?, counted(1)?);
    let centre = exactly(2, 2)?;
    let affine = exactly(3, 3)?;
    let size = exactly(4, 2)?;
    let height = super::dimension("image size (height)", size[0])?;
    let width = super::dimension("image size (width)", size[1])?;
    let camera = ScaramuzzaCamera {
        pol,
        invpol,
        centre_row: centre[0],
        centre_col: centre[1],
        c: affine[0],
        d: affine[1],
        e: affine[2],
        width,
        height,
    };
    camera.validate().map_err(|e| ParseError::new("model", e))?;
    Ok(Calibration {
        format: Format::OcamCalib,
        camera: Camera::from(camera),
        name: None,
    })
}
