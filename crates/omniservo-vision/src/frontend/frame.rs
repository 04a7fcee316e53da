//! The front end as a run's frame source: an image tracked when the run only follows it,
//! turned into identified bearing triplets (with their sensitivities to the projection
//! centre, when the robot fits it) when it measures. The simulator's rendered images and the
//! robot's camera go through this one adapter.

use super::{Correspondence, Frontend, FrontendError};
use image::GrayImage;
use nalgebra::Point2;
use omniservo::bearing::TripletSensitivity;
use omniservo::control::Measurement;
use omniservo::run::FrameSource;
use omniservo::{BearingTriplet, Camera};

/// One frame's identified correspondences, the buffers kept from frame to frame.
#[derive(Debug, Clone, Default)]
pub struct Correspondences {
    /// Each feature's id (stable over the run) and its bearing triplet.
    pub triplets: Vec<(usize, BearingTriplet)>,
    /// Parallel to `triplets` when the centre is fitted, else empty.
    pub sensitivities: Vec<TripletSensitivity>,
    /// Why the front end gave nothing for the last frame, if it did not.
    pub error: Option<FrontendError>,
}

impl Correspondences {
    /// The features seen in all three images, as bearings through `camera` (a pixel without
    /// a bearing drops its feature); `pixels`, when given, gets each current pixel by id.
    pub fn fill(
        &mut self,
        found: &[Correspondence],
        camera: &Camera,
        centre: bool,
        mut pixels: Option<&mut Vec<Option<Point2<f64>>>>,
    ) {
        self.triplets.clear();
        self.sensitivities.clear();
        self.error = None;
        for c in found {
            if let Some(p) = pixels.as_deref_mut() {
                if p.len() <= c.id {
                    p.resize(c.id + 1, None);
                }
                p[c.id] = Some(c.current);
            }
            let Some(t) = c.triplet(camera) else { continue };
            if centre {
                self.sensitivities.push(c.sensitivity(camera));
            }
            self.triplets.push((c.id, t));
        }
    }

    /// The measurement these stand for: the triplets (with sensitivities when fitted), or
    /// the front end's failure.
    pub fn measurement(&self) -> Measurement<'_> {
        match &self.error {
            Some(e) => Measurement::Failed(*e),
            None if self.sensitivities.is_empty() => Measurement::Triplets(&self.triplets),
            None => Measurement::TripletsWithCentre(&self.triplets, &self.sensitivities),
        }
    }
}

/// One camera image as a frame for [`omniservo::run::Run::frame`].
pub struct ImageFrame<'a> {
    pub frontend: &'a mut Frontend,
    pub image: &'a GrayImage,
    /// The camera bearings are read through.
    pub camera: &'a Camera,
    /// Whether the robot fits the projection centre (the sensitivities are computed).
    pub centre: bool,
    pub found: &'a mut Correspondences,
}

impl FrameSource for ImageFrame<'_> {
    fn track(&mut self) -> Result<(), FrontendError> {
        self.frontend.push(self.image).map(|_| ())
    }

    fn measure(&mut self) -> Measurement<'_> {
        match self.frontend.push(self.image) {
            Ok(found) => self.found.fill(&found, self.camera, self.centre, None),
            Err(e) => {
                self.found.triplets.clear();
                self.found.sensitivities.clear();
                self.found.error = Some(e);
            }
        }
        self.found.measurement()
    }
}
