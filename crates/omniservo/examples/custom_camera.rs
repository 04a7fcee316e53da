//! Bearings through a camera model of your own: `cargo run --example custom_camera`.
//!
//! `CameraModel` has two methods, pixel → unit ray and ray → pixel, both fallible; anything
//! that implements them gives bearings (`Bearing::from_pixel`). Here: an equidistant fisheye
//! looking up (r = f·θ from the optical axis), 1280×960, which sees down to 10° below the
//! horizon. Pixels of wall points are taken through it from three poses, read back into
//! bearings, and the tensor is estimated from them.

use nalgebra::{Point2, Point3, Unit, Vector3};
use omniservo::{Bearing, BearingTriplet, CameraModel, Estimator, Pose2, Tensor1D, TensorError};
use std::f64::consts::FRAC_PI_2;

/// An equidistant fisheye, optical axis up, image u along the robot's right, v forward.
struct Equidistant {
    f: f64,
    centre: Point2<f64>,
    size: (f64, f64),
    /// Largest angle from the optical axis that reaches the sensor, radians.
    max_theta: f64,
}

impl CameraModel for Equidistant {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        let theta = p.xy().norm().atan2(p.z);
        if theta > self.max_theta || p.norm() == 0.0 {
            return None;
        }
        let dir = p.xy().try_normalize(0.0)?;
        let px = self.centre + self.f * theta * dir;
        let inside = (0.0..self.size.0).contains(&px.x) && (0.0..self.size.1).contains(&px.y);
        inside.then_some(px)
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let d = pixel - self.centre;
        let theta = d.norm() / self.f;
        if theta > self.max_theta {
            return None;
        }
        let dir = d.try_normalize(0.0).unwrap_or_default();
        let ray = Vector3::new(theta.sin() * dir.x, theta.sin() * dir.y, theta.cos());
        Some(Unit::new_normalize(ray))
    }
}

/// A wall point seen from a camera 1 m above the floor at `pose`, in the robot frame.
fn in_robot_frame(pose: &Pose2, p: &Point3<f64>) -> Vector3<f64> {
    let local = pose.to_local(&p.xy());
    Vector3::new(local.x, local.y, p.z - 1.0)
}

fn main() -> Result<(), TensorError> {
    let camera = Equidistant {
        f: 300.0,
        centre: Point2::new(640.0, 480.0),
        size: (1280.0, 960.0),
        max_theta: FRAC_PI_2 + 10f64.to_radians(),
    };
    let poses = [
        Pose2::from_degrees(4.0, -9.0, 20.0), // initial
        Pose2::from_degrees(2.5, -6.0, 10.0), // current
        Pose2::ORIGIN,                        // target
    ];
    let points: Vec<Point3<f64>> = (0..16)
        .map(|k| {
            let a = f64::from(k) / 16.0 * std::f64::consts::TAU;
            Point3::new(
                12.0 * a.cos(),
                -7.0 + 14.0 * a.sin(),
                0.5 + 0.2 * f64::from(k % 10),
            )
        })
        .collect();
    let mut triplets = Vec::new();
    for p in &points {
        let bearings: Option<Vec<Bearing>> = poses
            .iter()
            .map(|pose| {
                let pixel = camera.project(&in_robot_frame(pose, p))?;
                Bearing::from_pixel(&camera, &pixel)
            })
            .collect();
        if let Some(b) = bearings {
            triplets.push(BearingTriplet::new(b[0], b[1], b[2]));
        }
    }
    println!(
        "{} of {} points seen in all three images",
        triplets.len(),
        points.len()
    );
    let estimate = Estimator::Calibrated.estimate(&triplets)?;
    let truth = Tensor1D::from_poses(&poses[0], &poses[1]);
    println!(
        "tensor through the custom camera: {:?}",
        estimate
            .tensor
            .normalized()?
            .0
            .map(|x| (x * 1e4).round() / 1e4)
    );
    println!(
        "distance to eq. (3): {:.1e}",
        estimate.tensor.projective_distance(&truth)
    );
    assert!(estimate.tensor.projective_distance(&truth) < 1e-9);
    Ok(())
}
