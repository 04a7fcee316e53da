//! `omniservo camera`: the calibration files other tools write (`../shared/data/calibrations/`)
//! read as what they say, the same camera from different files giving the same rays, and
//! every malformed or unknown file refused in one line naming the file and the key.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
}

fn calibrations() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/calibrations");
    assert!(
        dir.is_dir(),
        "calibrations not found at {} (shared/ beside the repo)",
        dir.display()
    );
    dir
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn camera(args: &[&std::ffi::OsStr]) -> Output {
    bin().arg("camera").args(args).output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// Exit 2 and one line on stderr holding every `needle`.
fn refused(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("omniservo-camera-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// What each file of the shared set gives: the unified model's parameters for OpenCV's and
/// Kalibr's, a refusal naming the model for the models this build does not know.
#[test]
fn every_shared_calibration_file_says_what_it_is() {
    let c = calibrations();
    let read = |f: &str| ok(&camera(&[c.join(f).as_os_str()]));
    let vmr = read("opencv-omnidir/vmr_omnidir.yml");
    for line in [
        "format: OpenCV cv::omnidir, YAML",
        "image: 1024 × 768 pixels",
        "xi: 1.1626668803623734",
        "fx, fy: 284.9424244402918, 284.40317559199866 px",
        "cx, cy: 515.3985352777304, 384.73989407742437 px",
        "distortion k1 k2 p1 p2: 0.08408965457148428 0.0377960292357215 0.0009844419326225091 0.0017215002410017847",
    ] {
        assert!(vmr.contains(line), "'{line}' not in:\n{vmr}");
    }
    assert!(read("opencv-omnidir/vmr_omnidir.xml").contains("format: OpenCV cv::omnidir, XML"));
    let mei = read("opencv-omnidir/mei_omnidir.yml");
    assert!(
        mei.contains("image: 1280 × 1024 pixels") && mei.contains("xi: 1.6870076634789"),
        "{mei}"
    );
    // The %YAML:1.0 header of OpenCV 3 and 4: the same camera, the same description.
    let mei10 = read("opencv-omnidir/mei_omnidir_yaml10.yml");
    assert_eq!(
        mei.lines().skip(1).collect::<Vec<_>>(),
        mei10.lines().skip(1).collect::<Vec<_>>()
    );
    let kalibr = read("kalibr/kalibr-wiki-omni-radtan-camchain.yaml");
    for line in [
        "camera: cam0",
        "xi: 0.671111239995445",
        "fx, fy: 770.7765589675081, 770.5559465743702 px",
        "image: 752 × 480 pixels",
    ] {
        assert!(kalibr.contains(line), "'{line}' not in:\n{kalibr}");
    }
    let cam1 = ok(&camera(&[
        c.join("kalibr/kalibr-wiki-omni-radtan-camchain.yaml")
            .as_os_str(),
        "--camera-name".as_ref(),
        "cam1".as_ref(),
    ]));
    assert!(cam1.contains("xi: 0.7476616047651173"), "{cam1}");
    let ds = read("basalt/tumvi_512_ds_calib.json");
    for line in [
        "format: Basalt calibration JSON",
        "camera: cam0",
        "model: double sphere",
        "image: 512 × 512 pixels",
        "xi, alpha: -0.17213086034353242, 0.5931177593944744",
        "fx, fy: 158.28600034966976, 158.2743455478755 px",
    ] {
        assert!(
            ds.contains(line),
            "'{line}' not in:
{ds}"
        );
    }
    let eucm = read("basalt/euroc_eucm_calib.json");
    for line in [
        "model: extended unified (EUCM",
        "image: 752 × 480 pixels",
        "alpha, beta: 0.5903365915227143, 1.127468196965374",
    ] {
        assert!(
            eucm.contains(line),
            "'{line}' not in:
{eucm}"
        );
    }
    let cam1 = ok(&camera(&[
        c.join("basalt/euroc_ds_calib.json").as_os_str(),
        "--camera-name".as_ref(),
        "cam1".as_ref(),
    ]));
    assert!(
        cam1.contains("camera: cam1") && !cam1.contains("349.7560023050409"),
        "{cam1}"
    );
    assert!(read("basalt/tumvi_512_eucm_calib.json").contains("alpha, beta: 0.6291060881178562"));
    assert!(read("basalt/euroc_ds_calib.json").contains("xi, alpha: -0.2409573942178872"));
    let kb4 = read("basalt/t265_kb4_calib.json");
    for line in [
        "model: Kannala–Brandt (KB4",
        "image: 848 × 800 pixels",
        "k1 k2 k3 k4: -0.006762412326815424 0.045170283325720005 -0.043515167278210636 0.008374959821591333",
    ] {
        assert!(kb4.contains(line), "'{line}' not in:\n{kb4}");
    }
    let ocam = read("ocamcalib/calib_results.txt");
    for line in [
        "format: OCamCalib calib_results.txt",
        "model: Scaramuzza's polynomial",
        "image: 748 × 480 pixels",
        "polynomial: -206.3866 0 0.00216561 -0.000004495456 0.00000001810639",
        "inverse polynomial: 12 coefficients",
        "affine c d e: 0.998881 -0.042038 0.045079",
        "cx, cy: 385.783141, 241.019976 px",
    ] {
        assert!(ocam.contains(line), "'{line}' not in:\n{ocam}");
    }
}

/// A simulated run's JSON for `args`.
fn simulated(args: &[&std::ffi::OsStr]) -> serde_json::Value {
    let out = ok(&bin()
        .args(["simulate", "--json"])
        .args(args)
        .output()
        .unwrap());
    serde_json::from_str(&out).unwrap()
}

/// The loop runs through the models the calibration tools write, not the unified one only:
/// Basalt's Kannala–Brandt T265 fisheye and OCamCalib's polynomial camera drive the robot to
/// the target with the paper's law and ours, the renderer and the tracker take them, and a
/// camera that sees none of the room's features from where the robot stands (EuRoC's, 90°
/// wide, looking up) stops the run with that reason.
#[test]
fn the_loop_runs_through_every_model_the_tools_write() {
    let c = calibrations();
    let t265 = c.join("basalt/t265_kb4_calib.json");
    let ocam = c.join("ocamcalib/calib_results.txt");
    let cal = |f: &Path| {
        ["--calibration".as_ref(), f.as_os_str()].map(|s: &std::ffi::OsStr| s.to_owned())
    };
    let table1 = simulated(&cal(&t265).each_ref().map(|s| s.as_os_str()));
    let runs = table1["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 12);
    for r in runs {
        assert_eq!(r["outcome"], "reached", "{r}");
        assert!(r["position_error_m"].as_f64().unwrap() < 0.01, "{r}");
    }
    assert_eq!(
        table1["config"]["robot"]["camera"]["calibrated"]["kannala_brandt"]["camera"]["width"],
        848
    );
    for (file, law) in [(&t265, "robust"), (&ocam, "robust"), (&ocam, "paper")] {
        let mut args = cal(file).to_vec();
        args.extend(["--start", "5,-5,45", "--law", law].map(Into::into));
        let v = simulated(&args.iter().map(|s| s.as_os_str()).collect::<Vec<_>>());
        let r = &v["runs"][0];
        assert_eq!(r["outcome"], "reached", "{}, {law}: {r}", file.display());
        assert!(r["position_error_m"].as_f64().unwrap() < 0.01, "{r}");
        assert!(r["heading_error_deg"].as_f64().unwrap() < 0.2, "{r}");
    }
    // Its output folder reads back into the report (the camera read is in the summary).
    let out = tmp("t265-run");
    ok(&bin()
        .args([
            "simulate",
            "--start",
            "5,-5,45",
            "--law",
            "robust",
            "--calibration",
        ])
        .arg(&t265)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("kannala_brandt"), "{summary}");
    assert!(out.join("report.html").is_file());
    let euroc = c.join("basalt/euroc_ds_calib.json");
    let mut args = cal(&euroc).to_vec();
    args.extend(["--start", "0,-8,0"].map(Into::into));
    let v = simulated(&args.iter().map(|s| s.as_os_str()).collect::<Vec<_>>());
    let r = &v["runs"][0];
    assert_eq!(r["outcome"], "failed", "{r}");
    assert!(
        r["failure"]
            .as_str()
            .unwrap()
            .contains("too few bearing triplets"),
        "{r}"
    );
    // Rendered through the fisheye at its size, and tracked through it.
    let frames = tmp("t265-frames");
    ok(&bin()
        .args([
            "render",
            "--pose",
            "0,-6,0",
            "--pose",
            "0.05,-5.95,1",
            "--samples",
            "1",
        ])
        .arg("--calibration")
        .arg(&t265)
        .arg("--out")
        .arg(&frames)
        .output()
        .unwrap());
    let img = image::open(frames.join("frame_0001.png")).unwrap();
    assert_eq!((img.width(), img.height()), (848, 800));
    let tracked = ok(&bin()
        .arg("track")
        .arg(&frames)
        .arg("--calibration")
        .arg(&t265)
        .arg("--json")
        .output()
        .unwrap());
    let v: serde_json::Value = serde_json::from_str(&tracked).unwrap();
    assert!(v["tracked_to_target"].as_u64().unwrap_or(0) > 20, "{v}");
}

/// Kalibr's other models, written as Kalibr writes them: pinhole + equidistant is
/// Kannala–Brandt, ds and eucm take no distortion; each read as what it says.
#[test]
fn kalibr_camchains_of_the_other_models_are_read() {
    let cam0 = |model: &str, intrinsics: &str, distortion: &str, coeffs: &str| {
        format!(
            "cam0:\n  camera_model: {model}\n  intrinsics: [{intrinsics}]\n  \
             distortion_model: {distortion}\n  distortion_coeffs: [{coeffs}]\n  \
             resolution: [752, 480]\n  rostopic: /cam0/image_raw\n"
        )
    };
    for (file, text, lines) in [
        (
            "kb4.yaml",
            cam0(
                "pinhole",
                "461.6, 460.3, 366.4, 249.1",
                "equidistant",
                "-0.01, 0.04, -0.04, 0.008",
            ),
            vec![
                "model: Kannala–Brandt",
                "k1 k2 k3 k4: -0.01 0.04 -0.04 0.008",
                "fx, fy: 461.6, 460.3 px",
            ],
        ),
        (
            "ds.yaml",
            cam0("ds", "-0.24, 0.57, 349.8, 348.7, 365.9, 249.3", "none", ""),
            vec![
                "model: double sphere",
                "xi, alpha: -0.24, 0.57",
                "cx, cy: 365.9, 249.3 px",
            ],
        ),
        (
            "eucm.yaml",
            cam0("eucm", "0.59, 1.13, 460.8, 459.4, 365.9, 249.3", "none", ""),
            vec![
                "model: extended unified",
                "alpha, beta: 0.59, 1.13",
                "fx, fy: 460.8, 459.4 px",
            ],
        ),
    ] {
        let path = tmp(file);
        std::fs::write(&path, text).unwrap();
        let out = ok(&camera(&[path.as_os_str()]));
        assert!(out.contains("format: Kalibr camchain YAML"), "{out}");
        for line in lines {
            assert!(out.contains(line), "{file}: '{line}' not in:\n{out}");
        }
    }
    let path = tmp("ds-short.yaml");
    std::fs::write(
        &path,
        cam0("ds", "0.57, 349.8, 348.7, 365.9, 249.3", "none", ""),
    )
    .unwrap();
    refused(
        &camera(&[path.as_os_str()]),
        &["cam0.intrinsics", "5 values", "has 6"],
    );
}

/// One camera calibrated twice by Basalt, as double sphere and as EUCM: the two models'
/// rays agree to what the calibrations allow (TUM-VI inside its 250 px image circle: median
/// 0.0026°, max 0.0063°; EuRoC over the whole image: median 0.0006°, max 0.0069°).
#[test]
fn basalts_ds_and_eucm_of_one_camera_give_the_same_rays() {
    let c = calibrations();
    for (camera_name, (w, h), (cx, cy), circle) in [
        ("tumvi_512", (512, 512), (255.0, 257.0), 250.0),
        ("euroc", (752, 480), (366.0, 249.0), f64::INFINITY),
    ] {
        let pixels: Vec<(f64, f64)> = (0..h)
            .step_by(8)
            .flat_map(|v| (0..w).step_by(8).map(move |u| (f64::from(u), f64::from(v))))
            .filter(|(u, v)| (u - cx).hypot(v - cy) <= circle)
            .collect();
        let csv = pixel_csv(&pixels);
        let run = |model: &str| {
            let file = c.join(format!("basalt/{camera_name}_{model}_calib.json"));
            rays(&ok(&camera(&[
                file.as_os_str(),
                "--pixels".as_ref(),
                csv.as_os_str(),
            ])))
        };
        let (ds, eucm) = (run("ds"), run("eucm"));
        let mut angles: Vec<f64> = ds
            .iter()
            .zip(&eucm)
            .map(|(a, b)| {
                let (a, b) = (a.expect("ds sees it"), b.expect("eucm sees it"));
                let dot: f64 = (0..3).map(|k| a[k] * b[k]).sum();
                dot.min(1.0).acos().to_degrees()
            })
            .collect();
        angles.sort_by(f64::total_cmp);
        let (median, max) = (angles[angles.len() / 2], angles[angles.len() - 1]);
        assert!(angles.len() > 3000, "{camera_name}: {}", angles.len());
        assert!(
            median < 0.005 && max < 0.01,
            "{camera_name}: median {median}°, max {max}°"
        );
    }
}

fn pixel_csv(points: &[(f64, f64)]) -> PathBuf {
    // A file of its own per call: the tests run in parallel threads of one process.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = tmp(&format!("pixels-{n}.csv"));
    let mut s = String::from("u,v\n");
    for (u, v) in points {
        s += &format!("{u},{v}\n");
    }
    std::fs::write(&path, s).unwrap();
    path
}

/// Parsed `u,v,x,y,z,theta` rows (None where the pixel sees nothing).
fn rays(out: &str) -> Vec<Option<[f64; 4]>> {
    out.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (!f[2].is_empty()).then(|| std::array::from_fn(|k| f[2 + k].parse().unwrap()))
        })
        .collect()
}

/// The VMR camera from OpenCV's YAML, OpenCV's XML and our TOML (configs/vmr-camera.toml):
/// the same ray and bearing at every pixel the TOML's elevation band keeps, to 1e-12.
#[test]
fn one_camera_from_three_files_gives_the_same_rays() {
    let grid: Vec<(f64, f64)> = (0..1024)
        .step_by(37)
        .flat_map(|u| {
            (0..768)
                .step_by(29)
                .map(move |v| (f64::from(u) + 0.25, f64::from(v) - 0.5))
        })
        .collect();
    let csv = pixel_csv(&grid);
    let c = calibrations();
    let run = |file: &Path| {
        rays(&ok(&camera(&[
            file.as_os_str(),
            "--pixels".as_ref(),
            csv.as_os_str(),
        ])))
    };
    let yaml = run(&c.join("opencv-omnidir/vmr_omnidir.yml"));
    let xml = run(&c.join("opencv-omnidir/vmr_omnidir.xml"));
    let toml = run(&repo().join("configs/vmr-camera.toml"));
    let mut compared = 0;
    for ((a, b), t) in yaml.iter().zip(&xml).zip(&toml) {
        assert_eq!(a, b, "YAML and XML differ");
        if let (Some(a), Some(t)) = (a, t) {
            let d = a
                .iter()
                .zip(t)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(d < 1e-12, "{a:?} vs {t:?}");
            compared += 1;
        }
        // The TOML's band keeps a subset of what the file's model sees.
        assert!(t.is_none() || a.is_some());
    }
    assert!(compared > 300, "{compared} pixels compared");
}

/// Pixels to rays and back through `--rays`: the same pixels to 1e-9, and rays the camera
/// does not see left empty.
#[test]
fn rays_go_back_to_their_pixels() {
    let c = calibrations().join("opencv-omnidir/mei_omnidir.yml");
    let grid: Vec<(f64, f64)> = (0..1280)
        .step_by(53)
        .flat_map(|u| {
            (0..1024)
                .step_by(47)
                .map(move |v| (f64::from(u), f64::from(v)))
        })
        .collect();
    let csv = pixel_csv(&grid);
    let out = ok(&camera(&[
        c.as_os_str(),
        "--pixels".as_ref(),
        csv.as_os_str(),
    ]));
    let seen: Vec<((f64, f64), [f64; 4])> = grid
        .iter()
        .zip(rays(&out))
        .filter_map(|(p, r)| r.map(|r| (*p, r)))
        .collect();
    assert!(seen.len() > 200, "{}", seen.len());
    let ray_csv = tmp("rays.csv");
    let mut s = String::from("x,y,z\n");
    for (_, r) in &seen {
        s += &format!("{},{},{}\n", r[0], r[1], r[2]);
    }
    s += "0,0,-1\n";
    std::fs::write(&ray_csv, s).unwrap();
    let back = ok(&camera(&[
        c.as_os_str(),
        "--rays".as_ref(),
        ray_csv.as_os_str(),
    ]));
    let lines: Vec<&str> = back.lines().collect();
    assert_eq!(lines[0], "x,y,z,u,v");
    for (((u, v), _), line) in seen.iter().zip(&lines[1..]) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(
            (f[3] - u).abs() < 1e-9 && (f[4] - v).abs() < 1e-9,
            "{line} vs ({u}, {v})"
        );
    }
    assert!(
        lines.last().unwrap().ends_with(",,"),
        "{}",
        lines.last().unwrap()
    );
}

/// Malformed files: one line naming the file and the key, exit 2; never a silent default.
#[test]
fn malformed_calibrations_are_refused_naming_the_key() {
    let vmr =
        std::fs::read_to_string(calibrations().join("opencv-omnidir/vmr_omnidir.yml")).unwrap();
    let kalibr = std::fs::read_to_string(
        calibrations().join("kalibr/kalibr-wiki-omni-radtan-camchain.yaml"),
    )
    .unwrap();
    let basalt =
        std::fs::read_to_string(calibrations().join("basalt/tumvi_512_ds_calib.json")).unwrap();
    let ocam = std::fs::read_to_string(calibrations().join("ocamcalib/calib_results.txt")).unwrap();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "ocam-count.txt",
            ocam.replacen("5 -2.063866e+02", "6 -2.063866e+02", 1),
            vec!["polynomial", "says 6 coefficients and has 5"],
        ),
        (
            "ocam-word.txt",
            ocam.replacen("0.998881", "zero", 1),
            vec!["affine", "'zero' is not a finite number"],
        ),
        (
            "ocam-positive.txt",
            ocam.replacen("5 -2.063866e+02", "5 2.063866e+02", 1),
            vec!["model", "constant term must be negative"],
        ),
        (
            "ocam-short.txt",
            ocam.replacen("480 748", "480", 1),
            vec!["image size", "1 values, expected 2"],
        ),
        (
            "no-alpha.json",
            basalt.replacen("\"alpha\"", "\"alfa\"", 1),
            vec!["value0.intrinsics[0].intrinsics.alpha", "missing"],
        ),
        (
            "alpha-out-of-range.json",
            basalt.replacen("\"alpha\": 0.5931177593944744", "\"alpha\": 1.5", 1),
            vec!["value0.intrinsics[0].intrinsics", "alpha must be in [0, 1]"],
        ),
        (
            "no-resolution.json",
            basalt.replacen("\"resolution\"", "\"size\"", 1),
            vec!["value0.resolution[0]", "missing"],
        ),
        (
            "pinhole.json",
            basalt.replacen("\"camera_type\": \"ds\"", "\"camera_type\": \"pinhole\"", 1),
            vec![
                "camera_type",
                "Basalt's 'pinhole' model is not known to this build",
            ],
        ),
        (
            "not-basalt.json",
            "{\"cameras\": []}".to_string(),
            vec!["value0", "not a Basalt calibration"],
        ),
        (
            "no-xi.yml",
            vmr.replace("xi: !!opencv-matrix", "chi: !!opencv-matrix"),
            vec!["xi", "missing"],
        ),
        (
            "five-d.yml",
            vmr.replace("   cols: 4", "   cols: 5")
                .replace("0.0017215002410017847 ]", "0.0017215002410017847, 0.1 ]"),
            vec!["distortion_coefficients", "5 values"],
        ),
        (
            "nan.yml",
            vmr.replace("data: [ 1.1626668803623734 ]", "data: [ .nan ]"),
            vec!["xi", "not a finite number"],
        ),
        (
            "skew.yml",
            vmr.replace("284.9424244402918, 0.,", "284.9424244402918, 0.5,"),
            vec!["camera_matrix", "skew"],
        ),
        (
            "equidistant.yaml",
            kalibr.replacen(
                "distortion_model: radtan",
                "distortion_model: equidistant",
                1,
            ),
            vec![
                "cam0.distortion_model",
                "omni + equidistant",
                "not known to this build",
            ],
        ),
        (
            "ds.yaml",
            kalibr.replacen("camera_model: omni", "camera_model: ds", 1),
            vec![
                "cam0.distortion_model",
                "ds + radtan",
                "not known to this build",
            ],
        ),
        (
            "fisheye.yaml",
            kalibr.replacen("camera_model: omni", "camera_model: fisheye62", 1),
            vec!["cam0.camera_model", "'fisheye62'"],
        ),
        (
            "short.yaml",
            kalibr.replacen("intrinsics: [0.671111239995445, ", "intrinsics: [", 1),
            vec!["cam0.intrinsics", "4 values", "has 5"],
        ),
        (
            "garbage.yml",
            "%YAML 1.2\n---\n: : [\n".to_string(),
            vec!["yaml"],
        ),
        (
            "bad.xml",
            "<?xml version=\"1.0\"?><opencv_storage><xi>1</xi>".to_string(),
            vec!["xml"],
        ),
    ];
    for (name, text, needles) in cases {
        let path = tmp(name);
        std::fs::write(&path, text).unwrap();
        let mut n = vec![name];
        n.extend(needles);
        refused(&camera(&[path.as_os_str()]), &n);
    }
    let k = calibrations().join("kalibr/kalibr-wiki-omni-radtan-camchain.yaml");
    refused(
        &camera(&[k.as_os_str(), "--camera-name".as_ref(), "cam7".as_ref()]),
        &["cam7", "no such camera", "cam0, cam1"],
    );
    refused(
        &camera(&["/nonexistent/calib.yml".as_ref()]),
        &["/nonexistent/calib.yml", "file"],
    );
    // A bad pixel CSV names its line and column.
    let csv = tmp("bad-pixels.csv");
    std::fs::write(&csv, "u,v\n1,2\n3,NaN\n").unwrap();
    let vmr_file = calibrations().join("opencv-omnidir/vmr_omnidir.yml");
    refused(
        &camera(&[vmr_file.as_os_str(), "--pixels".as_ref(), csv.as_os_str()]),
        &["line 3", "column 'v'", "'NaN'"],
    );
}

/// `--calibration FILE` and `[robot.camera] calibration = "FILE"` (relative to the TOML's folder) give
/// the simulator the file's camera: the same run either way; a bad file is refused by the
/// commands as by `omniservo camera`.
#[test]
fn the_commands_take_a_calibration_file() {
    let yml = calibrations().join("opencv-omnidir/vmr_omnidir.yml");
    let sim = |extra: &[&std::ffi::OsStr]| {
        let o = bin()
            .args(["simulate", "--start", "1,-6,20", "--json"])
            .args(extra)
            .output()
            .unwrap();
        let out = ok(&o);
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        v
    };
    let flag = sim(&["--calibration".as_ref(), yml.as_os_str()]);
    let dir = tmp("cfg");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(&yml, dir.join("cam.yml")).unwrap();
    std::fs::write(
        dir.join("robot.toml"),
        "[robot.camera]\ncalibration = \"cam.yml\"\n",
    )
    .unwrap();
    let toml = sim(&["--config".as_ref(), dir.join("robot.toml").as_os_str()]);
    assert_eq!(flag["runs"], toml["runs"]);
    assert_eq!(flag["runs"][0]["outcome"], "reached", "{flag}");
    let preset = sim(&[]);
    assert_ne!(flag["runs"][0]["final"], preset["runs"][0]["final"]);
    assert!(
        flag["config"]["robot"]["camera"]["calibrated"]["unified"]["xi"] == 1.1626668803623734,
        "{flag}"
    );
    // Both a calibration and a full model in one TOML: refused.
    let both = std::fs::read_to_string(repo().join("configs/vmr-camera.toml"))
        .unwrap()
        .replace(
            "[robot.camera.model]",
            "[robot.camera]\ncalibration = \"cam.yml\"\n\n[robot.camera.model]",
        );
    std::fs::write(dir.join("both.toml"), both).unwrap();
    refused(
        &bin()
            .args(["simulate", "--config"])
            .arg(dir.join("both.toml"))
            .output()
            .unwrap(),
        &[
            "both.toml",
            "robot.camera.calibration",
            "robot.camera.model",
        ],
    );
    // render with the calibration: its image size; two frames for track.
    let frames = dir.join("frames");
    let o = bin()
        .args([
            "render",
            "--pose",
            "0,-6,0",
            "--pose",
            "0.1,-5.9,1",
            "--samples",
            "1",
        ])
        .arg("--calibration")
        .arg(&yml)
        .arg("--out")
        .arg(&frames)
        .output()
        .unwrap();
    ok(&o);
    let img = image::open(frames.join("frame_0000.png")).unwrap();
    assert_eq!((img.width(), img.height()), (1024, 768));
    let tracked = bin()
        .arg("track")
        .arg(&frames)
        .arg("--calibration")
        .arg(&yml)
        .arg("--json")
        .output()
        .unwrap();
    ok(&tracked);
    let bad = tmp("bad-cal.yml");
    std::fs::write(&bad, "%YAML 1.2\n---\nimage_width: 10\n").unwrap();
    for args in [
        vec![
            "simulate".as_ref(),
            "--calibration".as_ref(),
            bad.as_os_str(),
        ],
        vec![
            "render".as_ref(),
            "--pose".as_ref(),
            "0,0,0".as_ref(),
            "--calibration".as_ref(),
            bad.as_os_str(),
            "--out".as_ref(),
            dir.as_os_str(),
        ],
        vec![
            "track".as_ref(),
            frames.as_os_str(),
            "--calibration".as_ref(),
            bad.as_os_str(),
        ],
    ] {
        refused(
            &bin().args(&args).output().unwrap(),
            &["bad-cal.yml", "camera_matrix or K", "missing"],
        );
    }
    let o = bin()
        .args(["simulate", "--camera", "para", "--calibration"])
        .arg(&yml)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `estimate --calibration FILE` with pixel columns: bearings through the file's model. Pixels
/// made by the model itself (`camera --rays`) give the tensor of the exact bearings.
#[test]
fn estimate_takes_pixels_through_a_calibration() {
    use omniservo::{Bearing, Pose2};
    let yml = calibrations().join("opencv-omnidir/vmr_omnidir.yml");
    let poses = [
        Pose2::from_degrees(5.0, -10.0, 35.0),
        Pose2::from_degrees(3.0, -6.0, 20.0),
        Pose2::ORIGIN,
    ];
    // Points around the cameras, 0.4 m below to 1.5 m above the lens.
    let points: Vec<(nalgebra::Point2<f64>, f64)> = (0..40)
        .map(|k| {
            let a = f64::from(k) * 2.399_963;
            let r = 6.0 + f64::from(k % 7) * 2.0;
            (
                nalgebra::Point2::new(r * a.cos(), r * a.sin() - 7.0),
                -0.4 + 0.05 * f64::from(k % 39),
            )
        })
        .collect();
    let mut rays = String::from("x,y,z\n");
    let mut bearings = String::from("initial,current,target\n");
    for (p, dz) in &points {
        let mut row = Vec::new();
        for pose in &poses {
            let l = pose.to_local(p);
            rays += &format!("{},{},{}\n", l.x, l.y, dz);
            row.push(Bearing::of_point(pose, p).radians().to_string());
        }
        bearings += &(row.join(",") + "\n");
    }
    let (ray_csv, bearing_csv) = (tmp("est-rays.csv"), tmp("est-bearings.csv"));
    std::fs::write(&ray_csv, rays).unwrap();
    std::fs::write(&bearing_csv, bearings).unwrap();
    let px = ok(&camera(&[
        yml.as_os_str(),
        "--rays".as_ref(),
        ray_csv.as_os_str(),
    ]));
    let uv: Vec<String> = px
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert!(!f[3].is_empty(), "a ray not seen: {l}");
            format!("{},{}", f[3], f[4])
        })
        .collect();
    let mut pixels = String::from("u1,v1,u2,v2,u3,v3\n");
    for t in uv.chunks(3) {
        pixels += &(t.join(",") + "\n");
    }
    let pixel_csv = tmp("est-pixels.csv");
    std::fs::write(&pixel_csv, pixels).unwrap();
    let estimate = |args: &[&std::ffi::OsStr]| -> Vec<f64> {
        let o = bin()
            .arg("estimate")
            .args(args)
            .args(["--estimator", "linear", "--json"])
            .output()
            .unwrap();
        let v: serde_json::Value = serde_json::from_str(&ok(&o)).unwrap();
        v["normalized"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let from_pixels = estimate(&[
        pixel_csv.as_os_str(),
        "--calibration".as_ref(),
        yml.as_os_str(),
    ]);
    let exact = estimate(&[bearing_csv.as_os_str()]);
    for (a, b) in from_pixels.iter().zip(&exact) {
        assert!((a - b).abs() < 1e-9, "{from_pixels:?} vs {exact:?}");
    }
    // A pixel the model does not map (ξ > 1: nothing 5000 px out) names its line.
    std::fs::write(&pixel_csv, "u1,v1,u2,v2,u3,v3\n500,380,510,390,-5000,384\n").unwrap();
    let o = bin()
        .args(["estimate"])
        .arg(&pixel_csv)
        .arg("--calibration")
        .arg(&yml)
        .output()
        .unwrap();
    refused(&o, &["line 2", "(-5000, 384)", "sees nothing"]);
}

/// The real VMR and Mei sets' checkerboard corners, through the imported OpenCV files: each
/// corner (its board point placed by the calibration's own pose of that view) projected by
/// `omniservo camera FILE --rays` lands on the measured corner with OpenCV's RMS.
#[test]
fn real_corners_reproject_with_opencvs_rms_through_the_imported_files() {
    let real = repo().join("../shared/data/real-omni");
    for (set, file) in [
        ("vmr-catadioptric", "opencv-omnidir/vmr_omnidir.yml"),
        ("mei-paracatadioptric", "opencv-omnidir/mei_omnidir.yml"),
    ] {
        let cal: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(real.join(set).join("calibration.json")).unwrap(),
        )
        .unwrap();
        let views = &cal["extrinsics_board_to_cam"];
        let corners = std::fs::read_to_string(real.join(set).join("corners.csv")).unwrap();
        let (mut measured, mut csv) = (Vec::new(), String::from("x,y,z\n"));
        for line in corners.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let Some(view) = views.get(f[0]) else {
                continue;
            };
            let num = |i: usize| f[i].parse::<f64>().unwrap();
            let at = |key: &str, i: usize| view[key][i].as_f64().unwrap();
            let axis = nalgebra::Vector3::new(at("rvec", 0), at("rvec", 1), at("rvec", 2));
            let t = nalgebra::Vector3::new(at("tvec_mm", 0), at("tvec_mm", 1), at("tvec_mm", 2));
            let p = nalgebra::Rotation3::from_scaled_axis(axis)
                * nalgebra::Vector3::new(num(4), num(5), num(6))
                + t;
            csv += &format!("{},{},{}\n", p.x, p.y, p.z);
            measured.push((num(2), num(3)));
        }
        let path = tmp(&format!("{set}-corners.csv"));
        std::fs::write(&path, csv).unwrap();
        let out = ok(&camera(&[
            calibrations().join(file).as_os_str(),
            "--rays".as_ref(),
            path.as_os_str(),
        ]));
        let sq: f64 = out
            .lines()
            .skip(1)
            .zip(&measured)
            .map(|(l, (u, v))| {
                let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                (f[3] - u).powi(2) + (f[4] - v).powi(2)
            })
            .sum();
        let rms = (sq / measured.len() as f64).sqrt();
        let opencv = cal["rms_px"].as_f64().unwrap();
        assert!(measured.len() > 300, "{set}: {}", measured.len());
        assert!(
            (rms - opencv).abs() < 0.02,
            "{set}: RMS {rms} px vs OpenCV's {opencv}"
        );
    }
}

/// A configuration whose camera is another tool's file (`[robot.camera] calibration`) is that
/// file's camera, with the configuration's `mount` over it: the optical rays unchanged, the
/// bearings turned by the mount. A mount without such a file is refused.
#[test]
fn a_configuration_names_its_calibration_and_mounts_it() {
    let vmr = calibrations().join("opencv-omnidir/vmr_omnidir.yml");
    let write = |name: &str, extra: &str| {
        let path = tmp(name);
        let text = format!(
            "[robot.camera]\ncalibration = {:?}\n{extra}",
            vmr.to_str().unwrap()
        );
        std::fs::write(&path, text).unwrap();
        path
    };
    let plain = write("named.toml", "");
    let turned = write(
        "mounted.toml",
        "mount = { rotation = 1.5707963267948966 }\n",
    );
    let described = ok(&camera(&[plain.as_os_str()]));
    assert!(described.contains("xi: 1.1626668803623734"), "{described}");
    let csv = pixel_csv(&[(700.0, 384.0), (515.0, 600.0), (300.0, 200.0)]);
    let run = |toml: &PathBuf| {
        rays(&ok(&camera(&[
            toml.as_os_str(),
            "--pixels".as_ref(),
            csv.as_os_str(),
        ])))
    };
    let direct = rays(&ok(&camera(&[
        vmr.as_os_str(),
        "--pixels".as_ref(),
        csv.as_os_str(),
    ])));
    let (a, b) = (run(&plain), run(&turned));
    for ((d, a), b) in direct.iter().zip(&a).zip(&b) {
        let (d, a, b) = (d.unwrap(), a.unwrap(), b.unwrap());
        assert_eq!(d, a);
        assert_eq!(&a[..3], &b[..3], "optical rays do not depend on the mount");
        let turned_by = omniservo::geometry::wrap_angle(b[3] - a[3]);
        assert!(
            (turned_by.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "{turned_by}"
        );
    }
    assert!(ok(&camera(&[turned.as_os_str()])).contains("mount: the image turned by 90°"));
    let lone = tmp("lone-mount.toml");
    std::fs::write(&lone, "[robot.camera]\nmount = { rotation = 1.0 }\n").unwrap();
    let o = bin()
        .args(["simulate", "--start", "1,-6,20", "--config"])
        .arg(&lone)
        .output()
        .unwrap();
    refused(&o, &["robot.camera.mount", "robot.camera.calibration"]);
}

/// An empty file is not a camera (it read as a TOML naming none, the default camera, and
/// `simulate` ran with it): every command that takes a calibration refuses it, naming it.
#[test]
fn an_empty_calibration_file_is_refused() {
    let empty = tmp("empty.yml");
    std::fs::write(&empty, "").unwrap();
    let name = empty.to_str().unwrap();
    refused(&camera(&[empty.as_os_str()]), &[name, "empty"]);
    let o = bin()
        .args(["simulate", "--start", "1,-6,20", "--calibration", name])
        .output()
        .unwrap();
    refused(&o, &[name, "empty"]);
}
