//! `omniservo teach`, `repeat` and `route` on the built binary: a 4 m route taught, summed
//! up, drawn and repeated with its files; bad input refused in one line with exit 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn omniservo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(args)
        .output()
        .expect("run omniservo")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("omniservo-cli-tr-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// A one-line error and exit 2, mentioning `needle`.
fn refused(o: &Output, needle: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
}

#[test]
fn a_route_is_taught_summed_up_drawn_and_repeated() {
    let dir = tmp("route");
    let path = write(&dir, "path.csv", "x,y\n0,-12\n0,-8\n");
    let route = dir.join("route").display().to_string();
    let o = omniservo(&["teach", "--path", &path, "--out", &route]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "route.json",
        "key_000.png",
        "leg_000.csv",
        "odometry.csv",
        "taught.csv",
    ] {
        assert!(Path::new(&route).join(f).exists(), "{f}");
    }
    let plot = dir.join("plan.png").display().to_string();
    let o = omniservo(&["route", &route, "--plot", &plot]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("key images, 4.0 m, 0 turns"), "{text}");
    assert!(image::open(&plot).is_ok());
    let out = dir.join("repeat").display().to_string();
    let o = omniservo(&["repeat", &route, "--json", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["outcome"], "reached", "{doc}");
    for k in [
        "cross_track_rmse_m",
        "cross_track_max_m",
        "final_position_error_m",
        "final_heading_error_deg",
        "distance_m",
        "duration_s",
    ] {
        assert!(doc[k].is_f64(), "{k}: {doc}");
    }
    assert!(
        doc["final_position_error_m"].as_f64().unwrap() < 0.01,
        "{doc}"
    );
    assert!(doc["failure_kind"].is_null() && doc["key_images_passed"].as_u64() >= Some(3));
    let csv = std::fs::read_to_string(Path::new(&out).join("repeat.csv")).unwrap();
    assert!(
        csv.starts_with("t,x,y,phi,v,omega,key_image,phase,"),
        "{csv}"
    );
    assert!(csv.lines().count() > 50);
    for f in ["plan", "cross_track", "features"] {
        assert!(
            image::open(Path::new(&out).join(format!("{f}.png"))).is_ok(),
            "{f}"
        );
        assert!(Path::new(&out).join(format!("{f}.svg")).exists(), "{f}");
    }
    let result: serde_json::Value =
        serde_json::from_slice(&std::fs::read(Path::new(&out).join("result.json")).unwrap())
            .unwrap();
    assert_eq!(result, doc);
    // The report: the result's figures and the three figures inline, nothing fetched.
    let page = std::fs::read_to_string(Path::new(&out).join("report.html")).unwrap();
    for id in ["plan", "cross_track", "features"] {
        assert!(page.contains(&format!("<figure id=\"{id}\"><svg")), "{id}");
    }
    assert!(page.contains("cross_track_rmse_m") && page.contains("reached"));
    assert!(!page.contains("<script") && !page.contains("src=") && !page.contains("<link"));
    // A study over one start off the route each way: both join and finish.
    let study = dir.join("study").display().to_string();
    let args = [
        "sweep", "repeat", &route, "--starts", "1", "--json", "--out", &study,
    ];
    let o = omniservo(&[&args[..], &["--directions", "forward,reverse"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["summary"]["runs"], 2, "{doc}");
    assert_eq!(doc["summary"]["reached"], 2, "{doc}");
    assert_eq!(doc["conditions"].as_array().unwrap().len(), 2, "{doc}");
    for run in doc["runs"].as_array().unwrap() {
        assert_eq!(run["joined"], true, "{run}");
        assert!(
            run["final_position_error_m"].as_f64().unwrap() < 0.01,
            "{run}"
        );
        assert!(run["cross_track_rmse_m"].as_f64().unwrap() < 0.03, "{run}");
    }
    let rows = std::fs::read_to_string(Path::new(&study).join("sweep.csv")).unwrap();
    assert_eq!(rows.lines().count(), 3, "{rows}");
    assert!(image::open(Path::new(&study).join("starts.png")).is_ok());
    refused(
        &omniservo(&["sweep", "repeat", &route, "--speeds", "0.5,0"]),
        "--speeds 0",
    );
    refused(
        &omniservo(&["sweep", "repeat", &route, "--starts", "20000"]),
        "--starts 20000",
    );
    // A route of another version is refused, naming it.
    let json = Path::new(&route).join("route.json");
    let text = std::fs::read_to_string(&json).unwrap();
    std::fs::write(&json, text.replacen("\"version\": 1", "\"version\": 7", 1)).unwrap();
    refused(&omniservo(&["repeat", &route]), "version 7");
    refused(&omniservo(&["route", &route]), "version 7");
}

#[test]
fn bad_input_is_refused_in_one_line() {
    let dir = tmp("bad");
    let no_y = write(&dir, "no_y.csv", "x,z\n0,1\n1,2\n");
    let out = dir.join("r").display().to_string();
    refused(
        &omniservo(&["teach", "--path", &no_y, "--out", &out]),
        "'y'",
    );
    let nan = write(&dir, "nan.csv", "x,y\n0,-12\nnan,-8\n");
    refused(
        &omniservo(&["teach", "--path", &nan, "--out", &out]),
        "line 3",
    );
    // Inside the reference room's box at x 5–7, y −13 to −11.5.
    let boxed = write(&dir, "boxed.csv", "x,y\n0,-12\n6,-12\n");
    refused(
        &omniservo(&["teach", "--path", &boxed, "--out", &out]),
        "(6, -12)",
    );
    let one = write(&dir, "one.csv", "x,y\n0,-12\n");
    refused(&omniservo(&["teach", "--path", &one, "--out", &out]), "two");
    let ok = write(&dir, "ok.csv", "x,y\n0,-12\n0,-10\n");
    refused(
        &omniservo(&["teach", "--path", &ok, "--out", &out, "--speed", "0"]),
        "--speed 0",
    );
    let world = write(&dir, "w.toml", "version = 1\nheight = 3.0\n");
    let args = ["teach", "--path", &ok, "--out", &out, "--world", &world];
    refused(&omniservo(&args), "w.toml");
    refused(
        &omniservo(&["repeat", &dir.join("none").display().to_string()]),
        "route.json",
    );
    let o = omniservo(&["repeat", &out, "--image-noise", "nan"]);
    refused(&o, "--image-noise NaN");
}
