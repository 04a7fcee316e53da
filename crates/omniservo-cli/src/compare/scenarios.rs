//! The scenarios and claims of `omniservo compare`, as TOML: each scenario the flags of a
//! sweep, each claim a scenario, a peer and the tensor laws it is weighed against.

use crate::args::{LawArg, SweepArgs};
use crate::error::CliError;
use clap::{Parser, ValueEnum};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The built-in list (docs/peers.md, "Comparing the laws").
pub const BUILT_IN: &str = include_str!("../../scenarios/compare.toml");

/// A scenario file: its scenarios in order, and the claims they weigh.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    #[serde(rename = "scenario")]
    pub scenarios: Vec<Scenario>,
    #[serde(default, rename = "claim")]
    pub claims: Vec<Claim>,
}

/// One condition every law runs in.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    pub title: String,
    /// The flags of `omniservo sweep` (without --law, --out, --json, --shard).
    pub sweep: Vec<String>,
    /// Only these laws (default: every law compared).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub laws: Option<Vec<String>>,
    /// A figure's axis: the scenarios of one group drawn against their `x`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
}

/// A claim of the paper's, weighed on one scenario.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    pub name: String,
    pub statement: String,
    pub scenario: String,
    /// The law the paper argues against.
    pub peer: String,
    /// The tensor laws it is weighed against.
    pub tensor: Vec<String>,
}

/// A scenario's flags parsed as `omniservo sweep` parses them.
#[derive(Debug, Parser)]
#[command(
    name = "scenario",
    no_binary_name = true,
    allow_negative_numbers = true
)]
struct Flags {
    #[command(flatten)]
    sweep: SweepArgs,
}

/// Flags a scenario may not carry: compare sets or owns them.
const OWNED: [&str; 4] = ["--law", "--out", "--json", "--shard"];

impl Scenario {
    /// The scenario's sweep for `law`, or why its flags cannot be one.
    pub fn sweep_for(&self, law: LawArg) -> Result<SweepArgs, CliError> {
        let bad = |why: String| CliError::bad(format!("scenario '{}': {why}", self.name));
        if let Some(f) = self.sweep.iter().find(|f| OWNED.contains(&f.as_str())) {
            return Err(bad(format!("{f} is compare's to set")));
        }
        let flags = Flags::try_parse_from(&self.sweep).map_err(|e| {
            let text = e.to_string();
            bad(text
                .lines()
                .next()
                .unwrap_or("bad flags")
                .trim_start_matches("error: ")
                .into())
        })?;
        let mut sweep = flags.sweep;
        if sweep.merge.is_some() {
            return Err(bad("a sweep subcommand is not a scenario".into()));
        }
        sweep.sim.law = Some(law);
        Ok(sweep)
    }

    /// Whether `law` runs in this scenario.
    pub fn runs(&self, law: LawArg) -> bool {
        self.laws
            .as_ref()
            .is_none_or(|l| l.iter().any(|n| n == law_name(law)))
    }
}

/// A law's name as `--law` spells it.
pub fn law_name(law: LawArg) -> &'static str {
    law.kind().name()
}

/// The law a name spells, or an error naming where it was written.
pub fn law_of(name: &str, at: &str) -> Result<LawArg, CliError> {
    LawArg::from_str(name, false).map_err(|_| {
        CliError::bad(format!(
            "{at}: '{name}' is not a law (paper, robust, pbvs, epipolar, homography)"
        ))
    })
}

impl ScenarioFile {
    /// The built-in list, or `path`'s.
    pub fn load(path: Option<&Path>) -> Result<Self, CliError> {
        let (text, name) = match path {
            Some(p) => (
                std::fs::read_to_string(p)
                    .map_err(|e| CliError::io(&format!("cannot read '{}'", p.display()), e))?,
                p.display().to_string(),
            ),
            None => (BUILT_IN.to_string(), "the built-in scenarios".into()),
        };
        let file: Self = toml::from_str(&text).map_err(|e| {
            let first = e.to_string().lines().next().unwrap_or("").to_string();
            CliError::bad(format!("{name}: {first}"))
        })?;
        file.validate(&name)?;
        Ok(file)
    }

    /// Names unique, every law and claim's scenario known, every scenario's flags a sweep.
    fn validate(&self, file: &str) -> Result<(), CliError> {
        if self.scenarios.is_empty() {
            return Err(CliError::bad(format!("{file}: no [[scenario]]")));
        }
        for (i, s) in self.scenarios.iter().enumerate() {
            if self.scenarios[..i].iter().any(|o| o.name == s.name) {
                return Err(CliError::bad(format!(
                    "{file}: scenario '{}' twice",
                    s.name
                )));
            }
            for l in s.laws.iter().flatten() {
                law_of(l, &format!("scenario '{}'", s.name))?;
            }
            s.sweep_for(LawArg::Robust)?;
        }
        for c in &self.claims {
            let at = format!("claim '{}'", c.name);
            if !self.scenarios.iter().any(|s| s.name == c.scenario) {
                return Err(CliError::bad(format!("{at}: no scenario '{}'", c.scenario)));
            }
            law_of(&c.peer, &at)?;
            for t in &c.tensor {
                law_of(t, &at)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in list parses, and each of its scenarios is a sweep.
    #[test]
    fn the_built_in_scenarios_are_sweeps() {
        let f = ScenarioFile::load(None).unwrap();
        assert!(f.scenarios.len() >= 10);
        assert_eq!(f.claims.len(), 3);
        let s = f.scenarios.iter().find(|s| s.name == "grid-1px").unwrap();
        let sweep = s.sweep_for(LawArg::Epipolar).unwrap();
        assert_eq!(sweep.sim.noise_px, Some(1.0));
        assert_eq!(sweep.sim.law, Some(LawArg::Epipolar));
    }

    /// A flag compare owns, an unknown flag, a claim on a missing scenario and an unknown
    /// law are refused in one line naming the scenario or claim.
    #[test]
    fn bad_scenarios_are_named() {
        let cases = [
            ("[[scenario]]\nname = \"a\"\ntitle = \"t\"\nsweep = [\"--law\", \"paper\"]\n", "scenario 'a': --law"),
            ("[[scenario]]\nname = \"b\"\ntitle = \"t\"\nsweep = [\"--bogus\"]\n", "scenario 'b'"),
            ("[[scenario]]\nname = \"c\"\ntitle = \"t\"\nsweep = []\n[[claim]]\nname = \"k\"\nstatement = \"s\"\nscenario = \"z\"\npeer = \"pbvs\"\ntensor = [\"paper\"]\n", "claim 'k': no scenario 'z'"),
            ("[[scenario]]\nname = \"d\"\ntitle = \"t\"\nsweep = []\nlaws = [\"ibvs\"]\n", "'ibvs' is not a law"),
            ("[[scenario]]\nname = \"e\"\ntitle = \"t\"\nsweep = []\n[[scenario]]\nname = \"e\"\ntitle = \"t\"\nsweep = []\n", "scenario 'e' twice"),
        ];
        let dir = std::env::temp_dir().join(format!("omniservo-scenarios-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (i, (text, want)) in cases.iter().enumerate() {
            let p = dir.join(format!("{i}.toml"));
            std::fs::write(&p, text).unwrap();
            let e = ScenarioFile::load(Some(&p)).unwrap_err().to_string();
            assert!(e.contains(want), "{text} -> {e}");
            assert!(!e.contains('\n'), "{e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
