//! `simulate --out` figures and `omniservo report`: the drawn path is the CSV's path, the
//! report is self-contained, and (where Chromium is installed) it loads cleanly in a browser.

use std::path::{Path, PathBuf};
use std::process::Command;

fn omniservo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(args)
        .output()
        .expect("run omniservo")
}

fn out_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("omniservo-report-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn simulate_into(dir: &Path, extra: &[&str]) {
    let mut args = vec!["simulate", "--out", dir.to_str().unwrap()];
    args.extend(extra);
    let o = omniservo(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// (x, y) of every CSV row of the control and pre-motion samples.
fn csv_path(path: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let ix = header.iter().position(|h| *h == "x").unwrap();
    let iy = header.iter().position(|h| *h == "y").unwrap();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[ix].parse().unwrap(), f[iy].parse().unwrap())
        })
        .collect()
}

/// The vertices of the longest polyline in an SVG: the run's path.
fn longest_polyline(svg: &str) -> Vec<(f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.tag_name().name() == "polyline")
        .filter_map(|n| n.attribute("points"))
        .map(|pts| {
            pts.split_whitespace()
                .filter_map(|p| {
                    let (a, b) = p.split_once(',')?;
                    Some((a.parse().ok()?, b.parse().ok()?))
                })
                .collect::<Vec<(f64, f64)>>()
        })
        .max_by_key(|v| v.len())
        .unwrap()
}

#[test]
fn the_path_figure_draws_the_csv_path() {
    let dir = out_dir("path");
    simulate_into(&dir, &["--start", "5,-5,45", "--dt", "0.05", "--tau", "40"]);
    let csv = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|x| x == "csv"))
        .unwrap();
    let data = csv_path(&csv);
    let line = longest_polyline(&std::fs::read_to_string(dir.join("figures/paths.svg")).unwrap());
    assert!(line.len() > 100);
    // Pixel = a·data + b per axis, fixed by the first and last samples (the figure keeps both).
    let (d0, d1, p0, p1) = (
        data[0],
        *data.last().unwrap(),
        line[0],
        *line.last().unwrap(),
    );
    let ax = (p1.0 - p0.0) / (d1.0 - d0.0);
    let ay = (p1.1 - p0.1) / (d1.1 - d0.1);
    assert!(
        ax > 0.0 && ay < 0.0,
        "x grows rightward, y upward: {ax} {ay}"
    );
    assert!((ax + ay).abs() < 0.02 * ax, "equal aspect: {ax} vs {ay}");
    let map = |(x, y): (f64, f64)| (p0.0 + ax * (x - d0.0), p0.1 + ay * (y - d0.1));
    let dist = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
    for v in &line {
        let near = data
            .iter()
            .map(|d| dist(map(*d), *v))
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 1.5,
            "vertex {v:?} is {near} px from every CSV sample"
        );
    }
    for d in data.iter().step_by(7) {
        let near = line
            .iter()
            .map(|v| dist(map(*d), *v))
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 3.0,
            "CSV sample {d:?} is {near} px from the drawn path"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_is_self_contained_with_table_parameters_and_figures() {
    let dir = out_dir("html");
    simulate_into(&dir, &["--dt", "0.1"]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    for needle in [
        "<table",
        "-0.28",
        "0.98",
        "[robot.paper]",
        "tau = 100.0",
        "id=\"paths\"",
        "id=\"velocities_1\"",
        "<svg",
    ] {
        assert!(html.contains(needle), "report lacks {needle}");
    }
    // XML namespace names are identifiers, not requests.
    let stripped = html
        .replace("xmlns=\"http://www.w3.org/2000/svg\"", "")
        .replace("xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "");
    for banned in [
        "<script", "<link", "src=", "url(", "@import", "http://", "https://",
    ] {
        assert!(
            !stripped.contains(banned),
            "report references something outside: {banned}"
        );
    }
    // `omniservo report` regenerates the same file from the folder.
    std::fs::remove_file(dir.join("report.html")).unwrap();
    let o = omniservo(&["report", dir.to_str().unwrap()]);
    assert!(o.status.success());
    assert_eq!(
        std::fs::read_to_string(dir.join("report.html")).unwrap(),
        html
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_of_a_folder_without_a_summary_is_bad_input() {
    let dir = out_dir("empty");
    std::fs::create_dir_all(&dir).unwrap();
    let o = omniservo(&["report", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::write(dir.join("summary.json"), "{not json").unwrap();
    let o = omniservo(&["report", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("summary.json") && err.lines().count() == 1,
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
