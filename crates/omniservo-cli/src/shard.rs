//! A study past one machine: `sweep --shard K/N` runs the K-th of N disjoint slices of a study
//! (every N-th run from the K-th, so each slice sees every start), and `sweep merge DIR…`
//! puts the slices' outputs back together into exactly what the whole study writes. No
//! scheduler of our own: a Slurm job array or GNU parallel runs the slices (docs/cli.md).

use crate::args::MergeArgs;
use crate::error::CliError;
use crate::sweep::{finish_study, SweepRow};
use omniservo_sim::Config;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One slice of a study: the runs whose index in the whole study is `index` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
    /// Runs in the whole study.
    #[serde(default)]
    pub runs: usize,
}

impl Shard {
    /// Whether the run at `position` of the whole study is this slice's.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index
    }
}

/// `K/N` as typed: 0 ≤ K < N.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N (e.g. 0/4), got '{s}'"))?;
    let number = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("'{x}' is not a whole number"))
    };
    let (index, count) = (number(k)?, number(n)?);
    if count == 0 || index >= count || count > 1_000_000 {
        return Err(format!(
            "'{s}': K must be in 0 ..= N − 1 and N in 1 ..= 1000000"
        ));
    }
    Ok(Shard {
        index,
        count,
        runs: 0,
    })
}

/// What `sweep.json` holds, as read back.
#[derive(Deserialize)]
struct Written {
    runs: Vec<SweepRow>,
    config: Config,
    shard: Option<Shard>,
}

fn read(dir: &Path) -> Result<Written, CliError> {
    let path = dir.join("sweep.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| CliError::bad(format!("cannot read '{}': {e}", path.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| CliError::bad(format!("'{}' is not a sweep's output: {e}", path.display())))
}

/// `omniservo sweep merge DIR… --out DIR`.
pub fn merge(args: &MergeArgs) -> Result<(), CliError> {
    let mut parts = Vec::new();
    for dir in &args.dirs {
        let written = read(dir)?;
        let shard = written.shard.ok_or_else(|| {
            CliError::bad(format!(
                "'{}' holds a whole study, not a --shard slice",
                dir.display()
            ))
        })?;
        parts.push((dir, shard, written));
    }
    let (_, first, head) = &parts[0];
    let (count, total, config) = (first.count, first.runs, head.config.clone());
    let mut slices: Vec<Option<Vec<SweepRow>>> = vec![None; count];
    for (dir, shard, written) in parts {
        let name = dir.display();
        if shard.count != count || shard.runs != total {
            return Err(CliError::bad(format!(
                "'{name}' is slice {}/{} of {} runs, the first is of {count} slices and {total} runs",
                shard.index, shard.count, shard.runs
            )));
        }
        if written.config != config {
            return Err(CliError::bad(format!(
                "'{name}' ran with another configuration than '{}'",
                args.dirs[0].display()
            )));
        }
        let want = (total + count - 1 - shard.index) / count;
        if written.runs.len() != want {
            return Err(CliError::bad(format!(
                "'{name}' holds {} runs of slice {}/{count}, which has {want}: unfinished?",
                written.runs.len(),
                shard.index
            )));
        }
        let slot = &mut slices[shard.index];
        if slot.is_some() {
            return Err(CliError::bad(format!(
                "slice {}/{count} given twice ('{name}')",
                shard.index
            )));
        }
        *slot = Some(written.runs);
    }
    let mut slices: Vec<std::vec::IntoIter<SweepRow>> = slices
        .into_iter()
        .enumerate()
        .map(|(k, s)| s.map(Vec::into_iter).ok_or(k))
        .collect::<Result<_, usize>>()
        .map_err(|k| CliError::bad(format!("slice {k}/{count} is missing")))?;
    // Back into the whole study's order: run i is slice i mod N's (i div N)-th.
    let rows: Vec<SweepRow> = (0..total)
        .filter_map(|i| slices[i % count].next())
        .collect();
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", args.out.display()), e))?;
    let mut csv = crate::sweep::open_csv(&args.out)?;
    for r in &rows {
        csv.serialize(r)
            .map_err(|e| CliError::io("cannot write sweep.csv", e))?;
    }
    csv.flush()
        .map_err(|e| CliError::io("cannot write sweep.csv", e))?;
    finish_study(&rows, &config, None, Some(&args.out), args.json)
}
