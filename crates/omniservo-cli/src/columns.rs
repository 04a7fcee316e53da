//! Named columns of a CSV file with a header: what `render --truth` and `teach --path` read.

use crate::error::CliError;
use std::path::Path;

/// Each row's line number and its cells in the columns `names` (in that order); errors name
/// the file and the missing column or the unreadable line.
pub fn columns<const N: usize>(
    path: &Path,
    names: [&str; N],
) -> Result<Vec<(u64, [String; N])>, CliError> {
    let bad = |m: String| CliError::bad(format!("'{}': {m}", path.display()));
    let mut r = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let h = r.headers().map_err(|e| bad(e.to_string()))?.clone();
    let mut at = [0; N];
    for (slot, n) in at.iter_mut().zip(names) {
        *slot = (h.iter().position(|x| x.trim() == n))
            .ok_or_else(|| bad(format!("needs a column '{n}'")))?;
    }
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        out.push((
            line,
            at.map(|c| rec.get(c).unwrap_or("").trim().to_string()),
        ));
    }
    Ok(out)
}

/// A cell as a finite number.
pub fn number(cell: &str) -> Option<f64> {
    cell.parse::<f64>().ok().filter(|x| x.is_finite())
}
