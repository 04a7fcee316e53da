//! `omniservo estimate`: the tensor from a user's CSV, robust to wrong rows, strict on input.

use nalgebra::Point2;
use omniservo::{Bearing, Pose2, Tensor1D};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn omniservo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(args)
        .output()
        .unwrap()
}

fn write(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("omniservo-est-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

fn geometry() -> (Pose2, Pose2, Vec<Point2<f64>>) {
    let c1 = Pose2::from_degrees(5.0, -10.0, 35.0);
    let c2 = Pose2::from_degrees(2.0, -5.0, 15.0);
    let pts = (0..40)
        .map(|k| {
            let a = k as f64 * 2.399;
            let r = 6.0 + (k % 7) as f64 * 2.3;
            Point2::new(r * a.cos(), r * a.sin() - 6.0)
        })
        .collect();
    (c1, c2, pts)
}

#[test]
fn recovers_the_tensor_and_flags_wrong_rows() {
    let (c1, c2, pts) = geometry();
    let mut csv = String::from("initial,current,target\n");
    for (k, p) in pts.iter().enumerate() {
        let b = [c1, c2, Pose2::ORIGIN].map(|c| Bearing::of_point(&c, p).radians());
        // Rows 0, 5, 10, ... carry a wrong current bearing.
        let cur = if k % 5 == 0 { b[1] + 0.7 } else { b[1] };
        csv.push_str(&format!("{},{},{}\n", b[0], cur, b[2]));
    }
    let path = write("good.csv", &csv);
    let o = omniservo(&["estimate", path.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let truth = Tensor1D::from_poses(&c1, &c2).normalized().unwrap();
    for (k, t) in doc["normalized"].as_array().unwrap().iter().enumerate() {
        assert!(
            (t.as_f64().unwrap() - truth.0[k]).abs() < 1e-8,
            "{k}: {t} vs {}",
            truth.0[k]
        );
    }
    let inliers: Vec<u64> = doc["inliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(inliers.len(), 32);
    assert!(inliers.iter().all(|i| i % 5 != 0));
    let text = omniservo(&["estimate", path.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("32 inliers"));
    let _ = std::fs::remove_file(path);
}

#[test]
fn pixel_columns_use_the_projection_centre() {
    let (c1, c2, pts) = geometry();
    let mut csv = String::from("u1,v1,u2,v2,u3,v3\n");
    for p in &pts {
        let px: Vec<String> = [c1, c2, Pose2::ORIGIN]
            .iter()
            .flat_map(|c| {
                let th = Bearing::of_point(c, p).radians();
                [
                    format!("{}", 500.0 + 200.0 * th.sin()),
                    format!("{}", 400.0 + 200.0 * th.cos()),
                ]
            })
            .collect();
        csv.push_str(&(px.join(",") + "\n"));
    }
    let path = write("px.csv", &csv);
    let with_centre = |flag: &str| {
        omniservo(&[
            "estimate",
            path.to_str().unwrap(),
            flag,
            "500,400",
            "--estimator",
            "calibrated",
            "--json",
        ])
    };
    let o = with_centre("--centre");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let truth = Tensor1D::from_poses(&c1, &c2).normalized().unwrap();
    assert!((doc["normalized"][3].as_f64().unwrap() - truth.t122()).abs() < 1e-8);
    // The American spelling is the same flag.
    let us = with_centre("--center");
    assert!(
        us.status.success(),
        "{}",
        String::from_utf8_lossy(&us.stderr)
    );
    assert_eq!(us.stdout, o.stdout);
    let o = omniservo(&["estimate", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--centre"));
    let _ = std::fs::remove_file(path);
}

#[test]
fn bad_files_are_one_line_errors_with_exit_2() {
    let cases = [
        ("hdr.csv", "a,b,c\n1,2,3\n", "header"),
        (
            "val.csv",
            "initial,current,target\n0.1,0.2,0.3\n0.1,oops,0.3\n",
            "oops",
        ),
        ("nan.csv", "initial,current,target\n0.1,NaN,0.3\n", "line 2"),
        (
            "few.csv",
            "initial,current,target\n0.1,0.2,0.3\n",
            "too few",
        ),
        ("short.csv", "initial,current,target\n0.1,0.2\n", "line 2"),
        ("bin.csv", "\u{0}\u{1}\u{2}", "header"),
    ];
    for (name, text, needle) in cases {
        let path = write(name, text);
        let o = omniservo(&["estimate", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
        let _ = std::fs::remove_file(path);
    }
    let o = omniservo(&["estimate", "/nonexistent/triplets.csv"]);
    assert_eq!(o.status.code(), Some(2));
}
