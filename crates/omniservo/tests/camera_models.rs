//! One harness for every camera model: round trips over the valid image, the analytic
//! Jacobians of project and unproject against central differences, points and pixels outside
//! the valid region refused, and never a NaN. The double sphere and EUCM parameters are
//! Basalt's calibrations of the TUM-VI and EuRoC cameras (`shared/data/calibrations/basalt`).

use nalgebra::{Matrix2x3, Matrix3x2, Point2, Vector3};
use omniservo::camera::{Distortion, ImageAxes};
use omniservo::{
    CameraModel, CameraPreset, DoubleSphereCamera, EucmCamera, KannalaBrandtCamera,
    ScaramuzzaCamera, UnifiedCamera,
};

/// A model and its image size.
struct Case {
    name: &'static str,
    model: Box<dyn CameraModel>,
    size: (u32, u32),
}

fn vmr(axes: ImageAxes) -> UnifiedCamera {
    UnifiedCamera {
        xi: 1.1626668803623734,
        gamma_u: 284.9424244402918,
        gamma_v: 284.40317559199866,
        u0: 515.3985352777304,
        v0: 384.73989407742437,
        width: 1024,
        height: 768,
        min_elevation: -0.436,
        max_elevation: 1.047,
        axes,
        distortion: Distortion {
            k1: 0.08408965457148428,
            k2: 0.0377960292357215,
            p1: 0.0009844419326225091,
            p2: 0.0017215002410017847,
        },
    }
}

fn cases() -> Vec<Case> {
    let mut v: Vec<Case> = CameraPreset::ALL
        .into_iter()
        .map(|p| {
            let c = p.camera();
            Case {
                name: p.name(),
                model: Box::new(c),
                size: (c.width, c.height),
            }
        })
        .collect();
    let turned = ImageAxes {
        rotation: 0.7,
        mirrored: true,
    };
    for (name, axes) in [
        ("vmr", ImageAxes::default()),
        ("vmr turned, mirrored", turned),
    ] {
        v.push(Case {
            name,
            model: Box::new(vmr(axes)),
            size: (1024, 768),
        });
    }
    v.push(Case {
        name: "ds tum-vi",
        model: Box::new(DoubleSphereCamera {
            fx: 158.28600034966976,
            fy: 158.2743455478755,
            cx: 254.96116578191652,
            cy: 256.8894394501779,
            xi: -0.17213086034353242,
            alpha: 0.5931177593944744,
            width: 512,
            height: 512,
        }),
        size: (512, 512),
    });
    v.push(Case {
        name: "ds euroc",
        model: Box::new(DoubleSphereCamera {
            fx: 349.7560023050409,
            fy: 348.72454229977035,
            cx: 365.89440762590147,
            cy: 249.32995565708703,
            xi: -0.2409573942178872,
            alpha: 0.566996899163044,
            width: 752,
            height: 480,
        }),
        size: (752, 480),
    });
    v.push(Case {
        name: "eucm tum-vi",
        model: Box::new(EucmCamera {
            fx: 191.14799836282188,
            fy: 191.13150963902817,
            cx: 254.9585771534443,
            cy: 256.88154645599445,
            alpha: 0.6291060881178562,
            beta: 1.0418067381860867,
            width: 512,
            height: 512,
        }),
        size: (512, 512),
    });
    v.push(Case {
        name: "eucm euroc",
        model: Box::new(EucmCamera {
            fx: 460.76484651566466,
            fy: 459.4051018049483,
            cx: 365.8937161309615,
            cy: 249.33499869752444,
            alpha: 0.5903365915227143,
            beta: 1.127468196965374,
            width: 752,
            height: 480,
        }),
        size: (752, 480),
    });
    v.push(Case {
        name: "kb4 t265",
        model: Box::new(KannalaBrandtCamera {
            fx: 286.60144163375526,
            fy: 286.4617087423328,
            cx: 422.2765876951761,
            cy: 395.2246466040553,
            k: [
                -0.006762412326815424,
                0.045170283325720005,
                -0.043515167278210636,
                0.008374959821591333,
            ],
            width: 848,
            height: 800,
        }),
        size: (848, 800),
    });
    v.push(Case {
        name: "ocamcalib",
        model: Box::new(ocamcalib_sample()),
        size: (748, 480),
    });
    v
}

/// OCamCalib's sample camera (shared/data/calibrations/ocamcalib/calib_results.txt).
fn ocamcalib_sample() -> ScaramuzzaCamera {
    ScaramuzzaCamera {
        pol: vec![
            -2.063866e+02,
            0.0,
            2.165610e-03,
            -4.495456e-06,
            1.810639e-08,
        ],
        invpol: vec![
            293.052431, 151.538629, -11.130942, 27.892086, 7.952091, -1.062672, 10.373416,
            1.171771, -6.054173, 0.762221, 3.136665, 0.865190,
        ],
        centre_row: 241.019976,
        centre_col: 385.783141,
        c: 0.998881,
        d: -0.042038,
        e: 0.045079,
        width: 748,
        height: 480,
    }
}

/// OCamCalib's own `world2cam`, written from its documentation: its fitted inverse
/// polynomial in its frame (first coordinate the row, z away from the scene). Our
/// projection, which solves the direct polynomial instead, must land where it does to that
/// fit's accuracy (0.0014 px at worst 20 px in from the border): the frame mapping checked against the
/// tool's own formula.
#[test]
fn ocamcalib_projection_agrees_with_the_tools_inverse_polynomial() {
    let m = ocamcalib_sample();
    let horner = |c: &[f64], x: f64| c.iter().rev().fold(0.0, |acc, &a| acc * x + a);
    let world2cam = |p: &Vector3<f64>| {
        let (x, y, z) = (p.y, p.x, -p.z);
        let n = x.hypot(y);
        let rho = horner(&m.invpol, (z / n).atan());
        let (x, y) = (x / n * rho, y / n * rho);
        Point2::new(x * m.e + y + m.centre_col, x * m.c + y * m.d + m.centre_row)
    };
    let mut worst = 0.0f64;
    // 20 px in from the border: OCamCalib's fit of its inverse reaches 0.02 px at the edge.
    for v in (20..460).step_by(20) {
        for u in (20..728).step_by(20) {
            let px = Point2::new(f64::from(u), f64::from(v));
            let Some(ray) = m.unproject(&px) else {
                continue;
            };
            worst = worst.max((world2cam(&ray) - px).norm());
        }
    }
    assert!(
        worst < 0.01,
        "OCamCalib's inverse polynomial is off by {worst} px"
    );
}

/// Pixels every `step` over the image (the last row and column included).
fn grid((w, h): (u32, u32), step: usize) -> impl Iterator<Item = Point2<f64>> {
    let (w, h) = (f64::from(w) - 1.0, f64::from(h) - 1.0);
    let us: Vec<f64> = (0..)
        .map(|k| (k * step) as f64)
        .take_while(|&u| u <= w)
        .collect();
    let vs: Vec<f64> = (0..)
        .map(|k| (k * step) as f64)
        .take_while(|&v| v <= h)
        .collect();
    vs.into_iter()
        .flat_map(move |v| {
            us.clone()
                .into_iter()
                .map(move |u| Point2::new(u + 0.25, v + 0.25))
        })
        .filter(move |p| p.x <= w && p.y <= h)
}

fn relative(a: f64, scale: f64) -> f64 {
    a / scale.max(f64::MIN_POSITIVE)
}

#[test]
fn every_model_round_trips_over_its_valid_image() {
    for c in cases() {
        let (mut seen, mut worst) = (0, 0.0f64);
        for px in grid(c.size, 4) {
            let Some(ray) = c.model.unproject(&px) else {
                continue;
            };
            assert!((ray.norm() - 1.0).abs() < 1e-12, "{}: {px:?}", c.name);
            let back = c.model.project(&ray).unwrap_or_else(|| {
                panic!("{}: {px:?} unprojects but does not project back", c.name)
            });
            worst = worst.max((back - px).norm());
            seen += 1;
        }
        assert!(seen > 1000, "{}: only {seen} pixels see", c.name);
        assert!(worst <= 1e-9, "{}: round trip off by {worst:e} px", c.name);
    }
}

/// The analytic Jacobians against central differences: ∂pixel/∂p at the rays of the image
/// (step 1e-6 on unit rays), ∂ray/∂pixel (step 1e-4 px): relative error ≤ 1e-6.
#[test]
fn every_models_jacobians_are_its_derivatives() {
    for c in cases() {
        let (mut checked, mut worst_p, mut worst_u) = (0, 0.0f64, 0.0f64);
        for px in grid(c.size, 23) {
            let Some(ray) = c.model.unproject(&px) else {
                continue;
            };
            let p = ray.into_inner() * 2.5;
            let (Some(j), Some(ju)) = (
                c.model.project_jacobian(&p),
                c.model.unproject_jacobian(&px),
            ) else {
                panic!("{}: no Jacobian at {px:?}", c.name);
            };
            let h = 1e-6 * p.norm();
            let mut fd = Matrix2x3::zeros();
            let mut inside = true;
            for k in 0..3 {
                let e = Vector3::ith(k, h);
                match (c.model.project(&(p + e)), c.model.project(&(p - e))) {
                    (Some(a), Some(b)) => fd.set_column(k, &((a - b) / (2.0 * h))),
                    _ => inside = false,
                }
            }
            let hp = 1e-4;
            let mut fdu = Matrix3x2::zeros();
            for k in 0..2 {
                let e = nalgebra::Vector2::ith(k, hp);
                match (c.model.unproject(&(px + e)), c.model.unproject(&(px - e))) {
                    (Some(a), Some(b)) => {
                        fdu.set_column(k, &((a.into_inner() - b.into_inner()) / (2.0 * hp)));
                    }
                    _ => inside = false,
                }
            }
            if !inside {
                continue; // at the edge of the valid region
            }
            worst_p = worst_p.max(relative((j - fd).norm(), j.norm()));
            worst_u = worst_u.max(relative((ju - fdu).norm(), ju.norm()));
            checked += 1;
        }
        assert!(checked > 100, "{}: {checked}", c.name);
        assert!(
            worst_p <= 1e-6,
            "{}: project Jacobian off by {worst_p:e}",
            c.name
        );
        assert!(
            worst_u <= 1e-6,
            "{}: unproject Jacobian off by {worst_u:e}",
            c.name
        );
    }
}

/// Behind the camera (the optical axis reversed), NaN and zero points project nowhere; NaN
/// pixels unproject to nothing; far outside the image nothing is NaN.
#[test]
fn outside_the_valid_region_is_refused_never_nan() {
    for c in cases() {
        for p in [
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(0.01, 0.0, -1.0),
            Vector3::zeros(),
            Vector3::new(f64::NAN, 0.0, 1.0),
            Vector3::new(f64::INFINITY, 0.0, 1.0),
        ] {
            assert_eq!(c.model.project(&p), None, "{}: {p:?}", c.name);
            assert_eq!(c.model.project_jacobian(&p), None, "{}: {p:?}", c.name);
        }
        for px in [
            Point2::new(f64::NAN, 10.0),
            Point2::new(10.0, f64::INFINITY),
        ] {
            assert!(c.model.unproject(&px).is_none(), "{}: {px:?}", c.name);
        }
        let (w, h) = (f64::from(c.size.0), f64::from(c.size.1));
        for k in 0..400 {
            let px = Point2::new(
                -3.0 * w + 7.0 * w * f64::from(k % 20) / 19.0,
                -3.0 * h + 7.0 * h * f64::from(k / 20) / 19.0,
            );
            if let Some(r) = c.model.unproject(&px) {
                assert!(r.iter().all(|x| x.is_finite()), "{}: {px:?}", c.name);
            }
            let a = f64::from(k) * 2.399_963;
            let z = 1.0 - 2.0 * (f64::from(k) + 0.5) / 400.0;
            let d = Vector3::new(
                (1.0 - z * z).sqrt() * a.cos(),
                (1.0 - z * z).sqrt() * a.sin(),
                z,
            );
            if let Some(q) = c.model.project(&d) {
                assert!(q.x.is_finite() && q.y.is_finite(), "{}: {d:?}", c.name);
                assert!(q.x >= 0.0 && q.y >= 0.0 && q.x <= w - 1.0 && q.y <= h - 1.0);
            }
        }
    }
}
