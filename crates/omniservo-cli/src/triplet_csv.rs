//! Reading bearing triplets from CSV for `omniservo estimate`.
//!
//! Two layouts, told apart by the header (column order free, extra columns ignored):
//! - bearings: `initial,current,target`, radians (or degrees with `--degrees`);
//! - pixels: `u1,v1,u2,v2,u3,v3` (top-left pixel centre at (0, 0)) with a projection centre,
//!   θ = atan2(u − u0, v − v0) in each image (image u along the robot's right, v forward),
//!   or through a camera model (distortion and mount included).

use omniservo::{Bearing, BearingTriplet};
use thiserror::Error;

/// Why a CSV could not be read as triplets.
#[derive(Debug, Error, PartialEq)]
pub enum CsvError {
    #[error("the CSV is empty")]
    Empty,
    #[error("line {line}: {reason}")]
    Malformed { line: u64, reason: String },
    #[error(
        "header needs columns initial,current,target (bearings) or u1,v1,u2,v2,u3,v3 (pixels); got '{0}'"
    )]
    Header(String),
    #[error(
        "pixel columns need a projection centre (--centre U0,V0) or a camera (--calibration FILE)"
    )]
    NoCentre,
    #[error("line {line}: pixel ({u}, {v}) sees nothing through the camera model")]
    Unseen { line: u64, u: f64, v: f64 },
    #[error("line {line}, column '{column}': '{value}' is not a finite number")]
    Value {
        line: u64,
        column: String,
        value: String,
    },
}

/// How to turn a row into bearings.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub degrees: bool,
    pub centre: Option<[f64; 2]>,
    /// Pixels through this model rather than about `centre`.
    pub camera: Option<omniservo::Camera>,
}

const BEARINGS: [&str; 3] = ["initial", "current", "target"];
const PIXELS: [&str; 6] = ["u1", "v1", "u2", "v2", "u3", "v3"];

/// Parses CSV text into triplets; every error names the line (and column) at fault.
pub fn parse(text: &str, layout: Layout) -> Result<Vec<BearingTriplet>, CsvError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| malformed(&e))?.clone();
    if header.is_empty() || header.iter().all(str::is_empty) {
        return Err(CsvError::Empty);
    }
    let find = |names: &[&str]| -> Option<Vec<usize>> {
        names
            .iter()
            .map(|n| header.iter().position(|h| h.eq_ignore_ascii_case(n)))
            .collect()
    };
    let (columns, pixels) = match (find(&BEARINGS), find(&PIXELS)) {
        (Some(c), _) => (c, false),
        (None, Some(c)) => (c, true),
        (None, None) => {
            return Err(CsvError::Header(
                header.iter().collect::<Vec<_>>().join(","),
            ))
        }
    };
    if pixels && layout.centre.is_none() && layout.camera.is_none() {
        return Err(CsvError::NoCentre);
    }
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| malformed(&e))?;
        let line = record.position().map_or(0, |p| p.line());
        let mut values = Vec::with_capacity(columns.len());
        for &c in &columns {
            let raw = record.get(c).unwrap_or("");
            let v = raw
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| CsvError::Value {
                    line,
                    column: header.get(c).unwrap_or("").to_string(),
                    value: raw.to_string(),
                })?;
            values.push(v);
        }
        out.push(to_triplet(&values, pixels, &layout, line)?);
    }
    Ok(out)
}

fn to_triplet(
    v: &[f64],
    pixels: bool,
    layout: &Layout,
    line: u64,
) -> Result<BearingTriplet, CsvError> {
    let b = if let (true, Some(camera)) = (pixels, &layout.camera) {
        let mut b = [Bearing::default(); 3];
        for (k, b) in b.iter_mut().enumerate() {
            let (u, v) = (v[2 * k], v[2 * k + 1]);
            *b = Bearing::from_pixel(camera, &nalgebra::Point2::new(u, v))
                .ok_or(CsvError::Unseen { line, u, v })?;
        }
        b
    } else if pixels {
        let [u0, v0] = layout.centre.unwrap_or([0.0, 0.0]);
        [0, 1, 2].map(|k| Bearing::new((v[2 * k] - u0).atan2(v[2 * k + 1] - v0)))
    } else if layout.degrees {
        [0, 1, 2].map(|k| Bearing::new(v[k].to_radians()))
    } else {
        [0, 1, 2].map(|k| Bearing::new(v[k]))
    };
    Ok(BearingTriplet::new(b[0], b[1], b[2]))
}

fn malformed(e: &csv::Error) -> CsvError {
    let line = e.position().map_or(0, |p| p.line());
    let reason = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => {
            format!("{len} fields where the header has {expected_len}")
        }
        csv::ErrorKind::Utf8 { .. } => "not valid UTF-8".to_string(),
        _ => e.to_string(),
    };
    CsvError::Malformed { line, reason }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const RAD: Layout = Layout {
        degrees: false,
        centre: None,
        camera: None,
    };

    #[test]
    fn bearings_and_pixels() {
        let t = parse("initial,current,target\n0.1,0.2,0.3\n", RAD).unwrap();
        assert_eq!(t[0].current, Bearing::new(0.2));
        let deg = Layout {
            degrees: true,
            centre: None,
            camera: None,
        };
        let t = parse("target,current,initial\n90,0,-90\n", deg).unwrap();
        assert!((t[0].initial.radians() + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let px = Layout {
            degrees: false,
            centre: Some([512.0, 384.0]),
            camera: None,
        };
        let t = parse("u1,v1,u2,v2,u3,v3\n612,384,512,484,512,284\n", px).unwrap();
        assert!((t[0].initial.radians() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(t[0].current, Bearing::new(0.0));
        assert!((t[0].target.radians().abs() - std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn errors_name_the_line_and_value() {
        let e = parse("initial,current,target\n0.1,0.2,0.3\n0.1,x,0.3\n", RAD).unwrap_err();
        assert_eq!(
            e,
            CsvError::Value {
                line: 3,
                column: "current".into(),
                value: "x".into()
            }
        );
        let e = parse("initial,current,target\n0.1,NaN,0.3\n", RAD).unwrap_err();
        assert!(matches!(e, CsvError::Value { line: 2, .. }));
        assert!(matches!(parse("a,b\n1,2\n", RAD), Err(CsvError::Header(_))));
        assert!(matches!(
            parse("u1,v1,u2,v2,u3,v3\n1,2,3,4,5,6\n", RAD),
            Err(CsvError::NoCentre)
        ));
        assert!(matches!(
            parse("initial,current,target\n1,2\n", RAD),
            Err(CsvError::Malformed { line: 2, .. })
        ));
        assert_eq!(parse("", RAD), Err(CsvError::Empty));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, rng_seed: proptest::test_runner::RngSeed::Fixed(3), ..ProptestConfig::default() })]

        /// Arbitrary bytes: triplets or a typed error, never a panic.
        #[test]
        fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
            let text = String::from_utf8_lossy(&bytes);
            let layout = Layout { degrees: false, centre: Some([1.0, 2.0]), camera: None };
            if let Ok(t) = parse(&text, layout) {
                prop_assert!(t.iter().all(|x| x.is_finite()));
            }
        }

        /// Valid-looking headers with arbitrary cells.
        #[test]
        fn arbitrary_cells_never_panic(cells in prop::collection::vec("[-0-9.eE,naif ]{0,12}", 0..12)) {
            let text = format!("initial,current,target\n{}\n", cells.join("\n"));
            let _ = parse(&text, RAD);
        }
    }
}
