//! `omniservo render`: PNG frames of the textured room along a trajectory.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
}

/// Three frames from (0, −8, 0°) to (0, −7, 10°), one ray per pixel, into `dir`.
fn render_trajectory(dir: &std::path::Path, extra: &[&std::ffi::OsStr]) -> std::process::Output {
    bin()
        .args([
            "render",
            "--from",
            "0,-8,0",
            "--to",
            "0,-7,10",
            "--frames",
            "3",
            "--samples",
            "1",
        ])
        .args(extra)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap()
}

#[test]
fn renders_a_trajectory_to_png_frames() {
    let dir = std::env::temp_dir().join(format!("omniservo-render-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = render_trajectory(&dir, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for k in 0..3 {
        let img = image::open(dir.join(format!("frame_{k:04}.png")))
            .unwrap()
            .to_luma8();
        assert_eq!(img.dimensions(), (1024, 768));
        let lit = img.pixels().filter(|p| p.0[0] > 0).count();
        assert!(lit > 200_000, "frame {k}: {lit} lit pixels");
    }
    // Ground truth: the exact motion of given first-frame points.
    let pts = dir.join("pts.csv");
    std::fs::write(&pts, "id,u,v\na,700.5,384.25\nb,512,600\n").unwrap();
    let o = render_trajectory(&dir, &["--truth".as_ref(), pts.as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let truth = std::fs::read_to_string(dir.join("truth.csv")).unwrap();
    assert!(
        truth.starts_with("frame,id,u,v\n0,a,700.5,384.25\n0,b,512,600\n"),
        "{truth}"
    );
    assert!(truth.lines().any(|l| l.starts_with("2,a,")), "{truth}");
    let poses = std::fs::read_to_string(dir.join("poses.csv")).unwrap();
    assert_eq!(poses.lines().count(), 4);
    assert!(
        poses.lines().nth(3).unwrap().ends_with(",0,-7,10"),
        "{poses}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_render_input_exits_2() {
    let out = std::env::temp_dir().join("omniservo-render-bad");
    for args in [
        vec!["render"],
        vec!["render", "--pose", "100,0,0"],
        vec!["render", "--from", "0,-8,0"],
        vec!["render", "--pose", "0,-8,0", "--samples", "0"],
        vec!["render", "--pose", "0,x,0"],
    ] {
        let o = bin().args(&args).arg("--out").arg(&out).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}
