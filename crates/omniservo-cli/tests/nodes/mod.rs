//! What the tests of the ROS 2 nodes share: running the `omniservo` binary as a child
//! process, and waiting for it with a bound.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
}

/// `omniservo ARGS…` started with its output captured.
#[allow(dead_code)] // tests/security.rs (a network namespace) and soak.rs (a log file) start their own
pub fn spawn(args: &[&str]) -> Child {
    bin()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for a process at most `limit`, killing it after; its stdout as JSON and stderr.
#[allow(dead_code)] // tests/soak.rs keeps its node up and kills it itself
pub fn finish(mut child: Child, limit: Duration) -> (Option<Value>, String) {
    let start = Instant::now();
    while start.elapsed() < limit && child.try_wait().unwrap().is_none() {
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = child.kill();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    (serde_json::from_slice(&out.stdout).ok(), err)
}

/// The Python of the independent peers (`interop/requirements.txt`, set up by `.ci/run`) when
/// it can import `modules`; `None` outside CI on a machine without them, a failure in CI.
#[allow(dead_code)] // the loopback tests (tests/ros.rs) need no peer
pub fn interop_python(modules: &str) -> Option<PathBuf> {
    let candidate = std::env::var_os("OMNISERVO_INTEROP_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("python3"));
    let ok = Command::new(&candidate)
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(candidate);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI must run the interop tests: no `{modules}` for {}",
        candidate.display()
    );
    eprintln!("skipped: no Python with `{modules}` (set OMNISERVO_INTEROP_PYTHON)");
    None
}
