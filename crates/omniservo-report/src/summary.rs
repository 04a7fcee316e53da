//! The JSON document of `--json` and `summary.json`: the contract of docs/cli.md.

use omniservo::geometry::wrap_angle;
use omniservo::Pose2;
use omniservo_record::{PaperCell, RunResult};
use serde::{Deserialize, Serialize};

/// JSON has no NaN: serde_json writes it as null, which reads back as NaN (a replayed bag
/// without odometry has no true pose).
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A pose as the contract spells it: metres and degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseSummary {
    #[serde(deserialize_with = "nan_if_null")]
    pub x: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub y: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub phi_deg: f64,
}

impl From<Pose2> for PoseSummary {
    fn from(p: Pose2) -> Self {
        Self {
            x: p.x,
            y: p.y,
            phi_deg: wrap_angle(p.phi).to_degrees(),
        }
    }
}

/// One run's score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    pub start: PoseSummary,
    #[serde(rename = "final")]
    pub final_pose: PoseSummary,
    pub switch_time_s: Option<f64>,
    pub tracking_mse: Option<f64>,
    pub outcome: String,
    pub phi1: String,
    /// φ1 as the robot estimated it (`phi1 = "estimated"`), degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi1_estimated_deg: Option<f64>,
    /// The projection centre's offset (u, v, pixels) the robust law had fitted at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_offset_px: Option<[f64; 2]>,
    #[serde(deserialize_with = "nan_if_null")]
    pub position_error_m: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub heading_error_deg: f64,
    pub failure: Option<String>,
    /// The failure's cause as a stable name ([`omniservo_record::RunFailure::kind`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure_kind: Option<String>,
    /// Table 1's final location for this cell (metres, degrees), when it is one.
    pub paper_final: Option<PoseSummary>,
    pub samples: usize,
    /// The run's CSV time series, relative to the output folder, when written.
    pub csv: Option<String>,
}

impl RunSummary {
    pub fn new(r: &RunResult, paper: Option<&PaperCell>) -> Self {
        Self {
            start: r.start.into(),
            final_pose: r.final_pose.into(),
            switch_time_s: r.switch_time,
            tracking_mse: r.tracking_mse.filter(|m| m.is_finite()),
            outcome: r.outcome.name().into(),
            phi1: r.phi1.name().into(),
            phi1_estimated_deg: r.phi1_estimated.map(f64::to_degrees),
            centre_offset_px: r.centre_offset_px,
            position_error_m: r.position_error(),
            heading_error_deg: r.heading_error_deg(),
            failure: r.failure.as_ref().map(ToString::to_string),
            failure_kind: r.failure.as_ref().map(|f| f.kind().to_string()),
            paper_final: paper.map(|c| PoseSummary {
                x: c.paper_final.0 / 100.0,
                y: c.paper_final.1 / 100.0,
                phi_deg: c.paper_final.2,
            }),
            samples: r.samples.len(),
            csv: None,
        }
    }
}

/// The whole document: every run and the configuration that produced them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub runs: Vec<RunSummary>,
    /// The configuration that produced them, as its producer wrote it (the simulator's
    /// `Config`, a replay's).
    pub config: serde_json::Value,
}
