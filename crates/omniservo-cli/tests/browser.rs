//! The report in headless Chromium (Debian's `chromium`, installed by `.ci/run`): no console
//! errors, no request leaving the file, and a screenshot that is not blank.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const CHROMIUM: &str = "/usr/bin/chromium";

struct PageLoad {
    console: Vec<String>,
    /// URLs the page itself asked for (browser-internal traffic excluded), other than file:.
    external: Vec<String>,
    screenshot: PathBuf,
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-browser-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Loads a file in headless Chromium with a net log and console logging on stderr.
fn load(page: &Path, work: &Path) -> PageLoad {
    let netlog = work.join("net.json");
    let screenshot = work.join("shot.png");
    let out = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,2000",
        ])
        .arg(format!(
            "--user-data-dir={}",
            work.join("profile").display()
        ))
        .arg(format!("--log-net-log={}", netlog.display()))
        .arg(format!("--screenshot={}", screenshot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("start chromium");
    assert!(
        out.status.success(),
        "chromium: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let console = String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    PageLoad {
        console,
        external: page_requests(&netlog),
        screenshot,
    }
}

/// Non-file URLs of URL_REQUEST_START_JOB events whose isolation key is the file page.
fn page_requests(netlog: &Path) -> Vec<String> {
    let log: Value = serde_json::from_str(&std::fs::read_to_string(netlog).unwrap()).unwrap();
    let start_job = &log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"];
    log["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| &e["type"] == start_job)
        .filter(|e| {
            e["params"]["network_isolation_key"]
                .as_str()
                .is_some_and(|k| k.contains("file://"))
        })
        .filter_map(|e| e["params"]["url"].as_str())
        .filter(|u| !u.starts_with("file:"))
        .map(str::to_string)
        .collect()
}

fn not_blank(png: &Path) -> bool {
    let img = image::open(png).unwrap().to_rgb8();
    let non_white = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    non_white > (img.width() * img.height() / 100) as usize
}

fn chromium_present() -> bool {
    if Path::new(CHROMIUM).exists() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI must install chromium (.ci/run)"
    );
    eprintln!("skipped: {CHROMIUM} is not installed (apt-get install chromium)");
    false
}

#[test]
fn the_detector_sees_console_errors_and_outside_requests() {
    if !chromium_present() {
        return;
    }
    let work = tmp("negative");
    let page = work.join("bad.html");
    std::fs::write(
        &page,
        "<html><body><script>console.error('boom')</script>\
         <img src=\"http://example.invalid/x.png\">text</body></html>",
    )
    .unwrap();
    let load = load(&page, &work);
    assert!(
        load.console.iter().any(|l| l.contains("boom")),
        "{:?}",
        load.console
    );
    assert_eq!(
        load.external,
        vec!["http://example.invalid/x.png".to_string()]
    );
    let _ = std::fs::remove_dir_all(&work);
}

#[test]
fn the_report_loads_cleanly_in_chromium() {
    if !chromium_present() {
        return;
    }
    let work = tmp("report");
    let out = work.join("study");
    let o = Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(["simulate", "--dt", "0.1", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    let load = load(&out.join("report.html"), &work);
    assert!(load.console.is_empty(), "console: {:?}", load.console);
    assert!(
        load.external.is_empty(),
        "requests leaving the file: {:?}",
        load.external
    );
    assert!(not_blank(&load.screenshot), "blank screenshot");
    let _ = std::fs::remove_dir_all(&work);
}
