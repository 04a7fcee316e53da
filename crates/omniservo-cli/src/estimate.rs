use crate::args::EstimateArgs;
use crate::error::CliError;
use crate::triplet_csv::{parse, Layout};
use omniservo::tensor::{angular_residual, msac};
use omniservo::{BearingTriplet, Estimator, RobustParams, Tensor1D};
use serde::Serialize;

#[derive(Serialize)]
struct Report {
    estimator: &'static str,
    triplets: usize,
    /// Unit-norm estimate, elements T111 … T222.
    tensor: [f64; 8],
    /// Divided by its own T121, eq. (6); null when T121 vanishes.
    normalized: Option<[f64; 8]>,
    /// (ξ1, ξ2) of the normalized tensor, eq. (8).
    outputs: Option<[f64; 2]>,
    singular_values: [f64; 3],
    null_ratio: f64,
    inliers: Vec<usize>,
    /// Angular residual of every triplet under the estimate, radians.
    residuals: Vec<f64>,
    iterations: Option<usize>,
}

/// `omniservo estimate FILE`.
pub fn run(args: &EstimateArgs) -> Result<(), CliError> {
    let text = std::fs::read_to_string(&args.file)
        .map_err(|e| CliError::bad(format!("cannot read '{}': {e}", args.file.display())))?;
    let camera = match &args.calibration {
        Some(file) => Some(
            omniservo_calib::load_named(file, None)
                .map_err(|e| CliError::bad(e.to_string()))?
                .camera,
        ),
        None => None,
    };
    let layout = Layout {
        degrees: args.degrees,
        centre: args.centre,
        camera,
    };
    let triplets = parse(&text, layout)
        .map_err(|e| CliError::bad(format!("'{}': {e}", args.file.display())))?;
    let report = estimate(args, &triplets)?;
    if args.json {
        let json = serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::io("cannot encode JSON", e))?;
        crate::output::print_document(&json)?;
    } else {
        print_text(&report);
    }
    Ok(())
}

fn estimate(args: &EstimateArgs, triplets: &[BearingTriplet]) -> Result<Report, CliError> {
    let estimator = args.estimator.estimator();
    let fail = |e: omniservo::TensorError| CliError::bad(format!("'{}': {e}", args.file.display()));
    let (est, inliers, iterations) = if estimator == Estimator::Msac {
        let mut params = RobustParams::default();
        if let Some(t) = args.threshold {
            params.threshold_rad = t;
        }
        params
            .validate()
            .map_err(|e| CliError::bad(format!("--threshold {}: {e}", params.threshold_rad)))?;
        let r = msac(triplets, &params).map_err(fail)?;
        (r.estimate, r.inliers, Some(r.iterations))
    } else {
        (
            estimator.estimate(triplets).map_err(fail)?,
            (0..triplets.len()).collect(),
            None,
        )
    };
    let normalized = est.tensor.normalized().ok();
    let c = est.conditioning;
    Ok(Report {
        estimator: estimator.name(),
        triplets: triplets.len(),
        tensor: est.tensor.0,
        normalized: normalized.map(|t| t.0),
        outputs: normalized.map(|t| t.outputs()),
        singular_values: [c.largest, c.second, c.smallest],
        null_ratio: c.null_ratio(),
        residuals: triplets
            .iter()
            .map(|t| angular_residual(&est.tensor, t))
            .collect(),
        inliers,
        iterations,
    })
}

fn print_text(r: &Report) {
    crate::outln!(
        "estimator {}, {} triplets, {} inliers",
        r.estimator,
        r.triplets,
        r.inliers.len()
    );
    crate::outln!("{:>6} {:>14} {:>14}", "", "unit norm", "÷ T121");
    for (k, name) in Tensor1D::NAMES.iter().enumerate() {
        let n = r
            .normalized
            .map_or("-".to_string(), |t| format!("{:.6}", t[k]));
        crate::outln!("{:>6} {:>14.6} {:>14}", name, r.tensor[k], n);
    }
    if let Some([a, b]) = r.outputs {
        crate::outln!("xi1 = {a:.6}, xi2 = {b:.6}");
    }
    crate::outln!(
        "singular values (largest, second, smallest) {:.3e} {:.3e} {:.3e}; null ratio {:.3e}",
        r.singular_values[0],
        r.singular_values[1],
        r.singular_values[2],
        r.null_ratio
    );
    let mut inl: Vec<f64> = r.inliers.iter().map(|&i| r.residuals[i]).collect();
    inl.sort_by(f64::total_cmp);
    if let Some(med) = inl.get(inl.len() / 2) {
        crate::outln!("median inlier residual {:.3e} rad", med);
    }
}
