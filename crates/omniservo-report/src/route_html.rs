//! The report of a repeat (`omniservo repeat --out DIR`): one self-contained HTML file
//! (inline SVG and style, no scripts, nothing fetched) with the result's figures as a table
//! and the plan, cross-track and matched-features figures.

use crate::html::{esc, STYLE};
use std::fmt::Write as _;

/// The page: `title`, the result's fields (name, value) as a table, then each figure
/// (name, SVG text) in the order given.
pub fn render(title: &str, fields: &[(String, String)], figures: &[(String, String)]) -> String {
    let mut h = String::new();
    let title = esc(title);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{title}</title><style>{STYLE}</style></head><body>\n<h1>{title}</h1>\n<table>\n"
    );
    for (name, value) in fields {
        let class = match value.as_str() {
            "reached" => " reached",
            "failed" => " failed",
            _ => "",
        };
        let _ = writeln!(
            h,
            "<tr><th>{}</th><td class=\"l{class}\">{}</td></tr>",
            esc(name),
            esc(value)
        );
    }
    h.push_str("</table>\n");
    for (name, svg) in figures {
        crate::html::figure(&mut h, "", name, svg);
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::render;

    #[test]
    fn the_page_holds_every_field_and_figure_escaped() {
        let fields = [
            ("outcome".to_string(), "reached".to_string()),
            ("reason".to_string(), "a < b & c".to_string()),
        ];
        let figures = [(
            "plan".to_string(),
            "<?xml?><svg id=\"p\"></svg>".to_string(),
        )];
        let page = render("repeat <office>", &fields, &figures);
        assert!(page.contains("<title>repeat &lt;office&gt;</title>"));
        assert!(page.contains("class=\"l reached\">reached"));
        assert!(page.contains("a &lt; b &amp; c"));
        assert!(page.contains("<figure id=\"plan\"><svg id=\"p\"></svg>"));
        assert!(!page.contains("<?xml"));
        assert!(!page.contains("<script"));
    }
}
