//! What `omniservo compare --out DIR` writes: `compare.json` (every run), `compare.md` (the
//! tables), `figures/` (paths side by side, the outcome against the noise) and
//! `report.html`; and the short answer on stdout.

use super::verdicts::{best, score, Verdict};
use super::{Cell, ScenarioResult};
use crate::args::LawArg;
use crate::error::CliError;
use omniservo_report::compare::{
    against, page, paths_side_by_side, LawCurve, LawPath, Section, Table,
};
use omniservo_report::{render_svg, Figure};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Serialize)]
struct Document<'a> {
    laws: Vec<&'static str>,
    /// Per scenario, the laws that rank first (most reached, then nearest).
    which_law: BTreeMap<&'a str, Vec<&'static str>>,
    claims: &'a [Verdict],
    scenarios: &'a [ScenarioResult],
}

/// Everything into `dir`.
pub fn write(
    dir: &Path,
    results: &[ScenarioResult],
    claims: &[Verdict],
    laws: &[LawArg],
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", dir.display()), e))?;
    let doc = Document {
        laws: laws
            .iter()
            .map(|l| super::scenarios::law_name(*l))
            .collect(),
        which_law: results
            .iter()
            .map(|r| (r.scenario.name.as_str(), best(r)))
            .collect(),
        claims,
        scenarios: results,
    };
    let json = serde_json::to_string_pretty(&doc)
        .map_err(|e| CliError::io("cannot encode compare.json", e))?;
    save(dir, "compare.json", &json)?;
    save(dir, "compare.md", &markdown(results, claims))?;
    let figures = figures(results);
    crate::output::figures::write_figures(dir, &figures)?;
    let svgs = figures
        .iter()
        .map(|f| render_svg(f).map(|s| (f.name.clone(), s)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::Failed(e.to_string()))?;
    save(
        dir,
        "report.html",
        &page("omniservo compare", &sections(results, claims, svgs)),
    )
}

fn save(dir: &Path, name: &str, text: &str) -> Result<(), CliError> {
    let path = dir.join(name);
    std::fs::write(&path, text)
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))
}

/// The header of a scenario's table.
const COLUMNS: [&str; 8] = [
    "law",
    "reached",
    "final error, median / p90 (all runs)",
    "median of those reached",
    "path (median)",
    "effort (median)",
    "time (median)",
    "failures",
];

/// A cell's row of its scenario's table.
fn cell_row(c: &Cell) -> Vec<String> {
    let s = &c.summary;
    let m = super::verdicts::reached_median(c);
    let failures: Vec<String> = s
        .failure_kinds
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect();
    vec![
        c.law.to_string(),
        format!("{}/{}", s.reached, s.runs),
        format!(
            "{} / {}",
            length(s.position_error_median_m),
            length(s.position_error_p90_m)
        ),
        if m.is_finite() {
            length(m)
        } else {
            "—".into()
        },
        format!("{:.1} m", c.path_median_m),
        format!("{:.2}", c.effort_median),
        format!("{:.0} s", c.time_median_s),
        failures.join(", "),
    ]
}

/// A length in the unit that reads: millimetres below 1 cm, centimetres below 1 m.
fn length(m: f64) -> String {
    match m.abs() {
        x if !x.is_finite() => "—".into(),
        x if x < 0.01 => format!("{:.1} mm", m * 1e3),
        x if x < 1.0 => format!("{:.1} cm", m * 1e2),
        _ => format!("{m:.2} m"),
    }
}

/// The tables "which law, when" and one per scenario, and the claims, as Markdown.
fn markdown(results: &[ScenarioResult], claims: &[Verdict]) -> String {
    let mut md = String::from("# omniservo compare\n\n## Which law, when\n\n");
    let laws: Vec<&str> = results
        .iter()
        .flat_map(|r| r.cells.iter().map(|c| c.law))
        .fold(Vec::new(), |mut v, l| {
            if !v.contains(&l) {
                v.push(l);
            }
            v
        });
    let _ = writeln!(md, "| scenario | {} | best |", laws.join(" | "));
    let _ = writeln!(md, "|---|{}---|", "---|".repeat(laws.len()));
    for r in results {
        let cells: Vec<String> = laws
            .iter()
            .map(|l| {
                r.cells
                    .iter()
                    .find(|c| c.law == *l)
                    .map_or("—".into(), score)
            })
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} |",
            r.scenario.name,
            cells.join(" | "),
            best(r).join(", ")
        );
    }
    md.push_str("\nEach cell: runs reached (within the success tolerance) of all, and the median final position error of those reached.\n\n## The paper's claims\n\n");
    for v in claims {
        let _ = writeln!(md, "- **{}** — {}", v.claim.name, v.claim.statement);
        for w in &v.weighings {
            let _ = writeln!(
                md,
                "  - against `{}`: **{}** ({})",
                w.tensor, w.verdict, w.evidence
            );
        }
    }
    for r in results {
        let _ = writeln!(md, "\n## {} — {}\n", r.scenario.name, r.scenario.title);
        let _ = writeln!(
            md,
            "`omniservo sweep {} --law L`\n",
            r.scenario.sweep.join(" ")
        );
        let _ = writeln!(md, "| {} |", COLUMNS.join(" | "));
        let _ = writeln!(md, "|{}", "---|".repeat(COLUMNS.len()));
        for c in &r.cells {
            let _ = writeln!(md, "| {} |", cell_row(c).join(" | "));
        }
    }
    md
}

/// A figure of each scenario's paths, and one per group against its `x`.
fn figures(results: &[ScenarioResult]) -> Vec<Figure> {
    let mut figs: Vec<Figure> = results
        .iter()
        .filter_map(|r| {
            let start = r.first_start?;
            let runs: Vec<LawPath> = r
                .cells
                .iter()
                .map(|c| LawPath {
                    law: c.law.into(),
                    start,
                    path: c.path.clone(),
                    outcome: c.runs.first().map_or(String::new(), |row| {
                        match row.outcome.as_str() {
                            "reached" => "reached".into(),
                            _ => row.failure_kind.clone(),
                        }
                    }),
                })
                .collect();
            let name = format!("paths_{}", file_stem(&r.scenario.name));
            Some(paths_side_by_side(
                &name,
                &format!("Paths from the first start: {}", r.scenario.title),
                &runs,
            ))
        })
        .collect();
    let mut groups: BTreeMap<&str, Vec<&ScenarioResult>> = BTreeMap::new();
    for r in results.iter().filter(|r| r.scenario.x.is_some()) {
        if let Some(g) = &r.scenario.group {
            groups.entry(g.as_str()).or_default().push(r);
        }
    }
    for (group, members) in groups {
        let mut curves: Vec<LawCurve> = Vec::new();
        for r in &members {
            for c in &r.cells {
                let point = (
                    r.scenario.x.unwrap_or(f64::NAN),
                    c.summary.success_rate,
                    super::verdicts::reached_median(c),
                );
                match curves.iter_mut().find(|k| k.law == c.law) {
                    Some(k) => k.points.push(point),
                    None => curves.push(LawCurve {
                        law: c.law.into(),
                        points: vec![point],
                    }),
                }
            }
        }
        for k in &mut curves {
            k.points.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let name = format!("against_{}", file_stem(group));
        figs.push(against(
            &name,
            &format!("Every law against the {group}"),
            group,
            &curves,
        ));
    }
    figs
}

/// A scenario name as a file name: letters, digits and '-', the rest '_'.
fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The report's sections: the short answer, the claims, then each scenario with its figure.
fn sections(
    results: &[ScenarioResult],
    claims: &[Verdict],
    svgs: Vec<(String, String)>,
) -> Vec<Section> {
    let figure = |name: &str| {
        svgs.iter()
            .filter(|(n, _)| n == name)
            .cloned()
            .collect::<Vec<_>>()
    };
    let which = Table {
        header: ["scenario", "best", "title"].map(String::from).to_vec(),
        rows: results
            .iter()
            .map(|r| {
                vec![
                    r.scenario.name.clone(),
                    best(r).join(", "),
                    r.scenario.title.clone(),
                ]
            })
            .collect(),
    };
    let mut out = vec![Section {
        heading: "Which law, when".into(),
        paragraphs: vec!["The law that reaches most runs in each scenario, the nearest median of those reached breaking ties.".into()],
        table: Some(which),
        figures: svgs.iter().filter(|(n, _)| n.starts_with("against_")).cloned().collect(),
    }];
    out.push(Section {
        heading: "The paper's claims".into(),
        paragraphs: claims
            .iter()
            .flat_map(|v| {
                let head = format!("{}: {}", v.claim.name, v.claim.statement);
                let each = v
                    .weighings
                    .iter()
                    .map(|w| format!("against {}: {} — {}", w.tensor, w.verdict, w.evidence));
                std::iter::once(head).chain(each).collect::<Vec<_>>()
            })
            .collect(),
        ..Section::default()
    });
    for r in results {
        out.push(Section {
            heading: format!("{} — {}", r.scenario.name, r.scenario.title),
            paragraphs: vec![format!(
                "omniservo sweep {} --law L",
                r.scenario.sweep.join(" ")
            )],
            table: Some(Table {
                header: COLUMNS.map(String::from).to_vec(),
                rows: r.cells.iter().map(cell_row).collect(),
            }),
            figures: figure(&format!("paths_{}", file_stem(&r.scenario.name))),
        });
    }
    out
}

/// The table "which law, when" and the claims' verdicts on stdout.
pub fn print(results: &[ScenarioResult], claims: &[Verdict]) {
    for r in results {
        let cells: Vec<String> = r
            .cells
            .iter()
            .map(|c| format!("{} {}", c.law, score(c)))
            .collect();
        crate::outln!(
            "{:<20} best: {:<24} {}",
            r.scenario.name,
            best(r).join(", "),
            cells.join("; ")
        );
    }
    for v in claims {
        for w in &v.weighings {
            crate::outln!(
                "claim '{}' against {}: {} ({})",
                v.claim.name,
                w.tensor,
                w.verdict,
                w.evidence
            );
        }
    }
}
