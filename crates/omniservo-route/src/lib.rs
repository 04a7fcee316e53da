//! A taught route as a directory (docs/teach-repeat.md, "The route directory"):
//!
//! - `route.json`: the version, the camera, each key image with its odometry pose and its
//!   distance along the route, each leg with the distance between its key images (the scale
//!   the bearings lack) and its feature count;
//! - `key_000.png`, …: the key images;
//! - `leg_000.csv`, …: each leg's features, `id,u_from,v_from,u_to,v_to` (pixels in the leg's
//!   two key images, tracked through the taught drive between them);
//! - `odometry.csv`: `t,x,y,phi`, the taught drive's odometry every frame (the route's frame);
//! - `taught.csv` (the simulator only): `t,x,y,phi`, the true taught trajectory.
//!
//! [`Route::geometry`] turns it into what the method crate repeats.

mod error;
mod file;
mod io;
mod join;
mod mask;
mod run;
mod teach;

pub use error::RouteFileError;
pub use file::{KeyImage, Leg, LegFeature, RouteFile, ROUTE_VERSION};
pub use run::{JoinError, Joined, RouteRun};
pub use teach::{turns, TeachError, TeachParams, Teacher};

use image::GrayImage;
use omniservo::route::{LegMap, RouteError, RouteGeometry, TaughtPath};
use omniservo::{Bearing, CameraModel, Pose2};

/// A route in memory: its description, key images, legs' features and taught odometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub file: RouteFile,
    pub key_images: Vec<GrayImage>,
    pub legs: Vec<Vec<LegFeature>>,
    /// `(t, pose)` of the taught drive every frame, in the route's frame.
    pub odometry: Vec<(f64, Pose2)>,
    /// The true taught trajectory, where a simulator knew it.
    pub taught: Option<Vec<(f64, Pose2)>>,
}

impl Route {
    /// Key-image poses, the taught path and each leg's map, bearings through `camera`.
    pub fn geometry<C: CameraModel + ?Sized>(
        &self,
        camera: &C,
    ) -> Result<RouteGeometry, RouteError> {
        let keys: Vec<Pose2> = self.file.key_images.iter().map(|k| k.pose).collect();
        let poses: Vec<Pose2> = self.odometry.iter().map(|(_, p)| *p).collect();
        let path = TaughtPath::new(&poses)?;
        let maps = (self.legs.iter().zip(self.file.legs.iter()))
            .map(|(features, leg)| {
                let pairs: Vec<(Bearing, Bearing)> = features
                    .iter()
                    .map(|f| {
                        let b = |p| Bearing::from_pixel(camera, &p);
                        match (b(f.from), b(f.to)) {
                            (Some(a), Some(b)) => (a, b),
                            _ => (Bearing::new(f64::NAN), Bearing::new(f64::NAN)),
                        }
                    })
                    .collect();
                let (from, to) = (keys[leg.from], keys[leg.to]);
                let mut map = LegMap::triangulate(&from, &to, &pairs);
                // Features without bearings triangulate to nothing.
                for (p, (a, _)) in map.points.iter_mut().zip(&pairs) {
                    if !a.is_finite() {
                        *p = None;
                    }
                }
                map
            })
            .collect();
        RouteGeometry::new(keys, path, maps)
    }

    /// The leg's features' pixels in the key image the leg starts from when driven in
    /// `direction`, by feature id.
    pub fn entry_pixels(
        &self,
        leg: usize,
        direction: omniservo::route::Direction,
    ) -> Vec<nalgebra::Point2<f64>> {
        let features = &self.legs[leg];
        match direction {
            omniservo::route::Direction::Forward => features.iter().map(|f| f.from).collect(),
            omniservo::route::Direction::Reverse => features.iter().map(|f| f.to).collect(),
        }
    }
}
