//! What the comparison concludes: the law to pick in each scenario, and each of the paper's
//! claims confirmed or refuted by the numbers of its scenario.

use super::scenarios::Claim;
use super::{Cell, ScenarioResult};
use serde::Serialize;
use std::cmp::Ordering;

/// A claim weighed against one tensor law.
#[derive(Debug, Clone, Serialize)]
pub struct Weighing {
    pub tensor: String,
    /// `confirmed`, `refuted`, or `undecided` (neither law has runs there).
    pub verdict: &'static str,
    /// The sentence with the numbers.
    pub evidence: String,
}

/// A claim and its weighings.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    #[serde(flatten)]
    pub claim: Claim,
    pub weighings: Vec<Weighing>,
}

/// How a cell ranks: more runs reached first, then the lower median error of those.
fn rank(a: &Cell, b: &Cell) -> Ordering {
    let rate = |c: &Cell| c.summary.success_rate;
    rate(b)
        .total_cmp(&rate(a))
        .then_with(|| reached_median(a).total_cmp(&reached_median(b)))
}

/// The median final position error over the runs that reached, metres (∞ with none).
pub fn reached_median(c: &Cell) -> f64 {
    let mut v: Vec<f64> = c
        .runs
        .iter()
        .filter(|r| r.outcome == "reached")
        .map(|r| r.position_error_m)
        .collect();
    match v.is_empty() {
        true => f64::INFINITY,
        false => crate::sweep::percentile(&mut v, 0.5),
    }
}

/// The laws that rank first in a scenario (more than one when they tie).
pub fn best(r: &ScenarioResult) -> Vec<&'static str> {
    let Some(top) = r.cells.iter().min_by(|a, b| rank(a, b)) else {
        return Vec::new();
    };
    r.cells
        .iter()
        .filter(|c| rank(c, top) == Ordering::Equal)
        .map(|c| c.law)
        .collect()
}

/// "reached/runs, median over those reached".
pub fn score(c: &Cell) -> String {
    let m = reached_median(c);
    let err = match m.is_finite() {
        true => format!("{:.1} mm", m * 1e3),
        false => "—".into(),
    };
    format!("{}/{} ({err})", c.summary.reached, c.summary.runs)
}

/// Each claim weighed on its scenario's cells.
pub fn weigh(claims: &[Claim], results: &[ScenarioResult]) -> Vec<Verdict> {
    claims
        .iter()
        .filter_map(|claim| {
            let r = results.iter().find(|r| r.scenario.name == claim.scenario)?;
            let cell = |law: &str| r.cells.iter().find(|c| c.law == law);
            let peer = cell(&claim.peer);
            let weighings = claim
                .tensor
                .iter()
                .map(|t| weighing(t, cell(t), &claim.peer, peer))
                .collect();
            Some(Verdict {
                claim: claim.clone(),
                weighings,
            })
        })
        .collect()
}

fn weighing(tensor: &str, t: Option<&Cell>, peer_name: &str, peer: Option<&Cell>) -> Weighing {
    let (Some(t), Some(p)) = (t, peer) else {
        return Weighing {
            tensor: tensor.into(),
            verdict: "undecided",
            evidence: format!("{tensor} or {peer_name} did not run in this scenario"),
        };
    };
    let verdict = match rank(t, p) {
        Ordering::Less => "confirmed",
        Ordering::Greater => "refuted",
        Ordering::Equal => "undecided",
    };
    let evidence = format!("{tensor} reached {}, {peer_name} {}", score(t), score(p));
    Weighing {
        tensor: tensor.into(),
        verdict,
        evidence,
    }
}
