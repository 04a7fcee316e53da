//! `measure = "images"`: the current view rendered at every control period and passed
//! through the image front end (matching, tracking, target refinement); no simulator
//! correspondence is used. Bearings come from the pixels through the believed camera.

use crate::config::Config;
use image::GrayImage;
use nalgebra::Point2;
use omniservo::bearing::TripletSensitivity;
use omniservo::{BearingTriplet, Camera, Pose2};
use omniservo_vision::frontend::{Correspondence, Correspondences, Frontend, FrontendError};
use omniservo_vision::render::Slab;
use omniservo_vision::{RenderedScene, Renderer, Room3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// One period's correspondences (with feature ids) and the current pixels by id.
pub type Observed = (
    Vec<(usize, BearingTriplet)>,
    Vec<TripletSensitivity>,
    Vec<Option<Point2<f64>>>,
);

/// What a real camera does to a rendered picture: a brightness gain (illumination) and
/// Gaussian sensor noise in gray levels, drawn afresh for every image from the run's seed.
#[derive(Debug, Clone)]
pub struct Appearance {
    pub gain: f64,
    noise: Option<Normal<f64>>,
    rng: ChaCha8Rng,
}

impl Appearance {
    /// The camera of a configuration's run: `sim.image_noise`, with `gain` for its views.
    pub fn new(config: &Config, gain: f64) -> Self {
        Self::with(config.sim.image_noise, config.sim.seed, gain)
    }

    /// A camera of sensor noise `sigma` (gray levels), its stream seeded by `seed`, with
    /// brightness `gain`.
    pub fn with(sigma: f64, seed: u64, gain: f64) -> Self {
        Self {
            gain,
            noise: (sigma > 0.0).then(|| Normal::new(0.0, sigma).expect("σ > 0 and finite")),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x6170_7065_6172_616e),
        }
    }

    /// The picture as the camera records it (unchanged with gain 1 and no noise).
    pub fn apply(&mut self, mut image: GrayImage) -> GrayImage {
        if self.gain == 1.0 && self.noise.is_none() {
            return image;
        }
        for p in image.pixels_mut() {
            let mut g = self.gain * f64::from(p.0[0]);
            if let Some(n) = &self.noise {
                g += n.sample(&mut self.rng);
            }
            p.0[0] = g.round().clamp(0.0, 255.0) as u8;
        }
        image
    }
}

/// Rendered pictures and the front end that reads them.
pub struct ImageSource {
    renderer: Renderer,
    /// The camera's effect on the initial and current views.
    appearance: Appearance,
    extraction: Camera,
    frontend: Frontend,
    /// Whether the robot fits the centre: each correspondence then comes with its
    /// bearings' sensitivities to it.
    centre: bool,
    /// Pixels of the matched features in the initial and target images (ids in order; the
    /// features found again during the run after the first match's).
    pub initial: Vec<Point2<f64>>,
    pub target: Vec<Point2<f64>>,
}

/// The renderer's room for the configured one: its walls, a 4 m ceiling (or higher than the
/// highest feature), and the reference room's boxes that fit inside.
pub fn room3(config: &Config) -> Room3 {
    let r = config.sim.room;
    let reference = Room3::default();
    let inside =
        |b: &Slab| b.min.x > r.x_min && b.max.x < r.x_max && b.min.y > r.y_min && b.max.y < r.y_max;
    Room3 {
        x: (r.x_min, r.x_max),
        y: (r.y_min, r.y_max),
        height: (r.z_max + 0.5).max(4.0),
        boxes: reference.boxes.into_iter().filter(inside).collect(),
        texture_seed: 0,
    }
}

impl ImageSource {
    /// Renders the target (at the origin) and initial images and matches them.
    pub fn new(config: &Config, start: Pose2) -> Result<Self, FrontendError> {
        let sim = &config.sim;
        let mut renderer = Renderer::new(RenderedScene {
            room: room3(config),
            camera: config.camera(),
            camera_height: sim.camera_height,
        });
        renderer.samples = sim.render_samples;
        let extraction = sim.faults.believed_camera(&config.camera());
        // The target image under the reference illumination, the views of this run under
        // `illumination`; the sensor's noise in every one.
        let mut appearance = Appearance::new(config, 1.0);
        let target = appearance.apply(renderer.render(&Pose2::ORIGIN));
        appearance.gain = sim.illumination;
        let initial = appearance.apply(renderer.render(&start));
        let frontend = Frontend::new(
            &target,
            &initial,
            &extraction,
            config.robot.frontend.clone(),
        )?;
        let (initial, target) = frontend.matched_pixels();
        Ok(Self {
            renderer,
            appearance,
            extraction,
            frontend,
            centre: crate::closed_loop::centre_sensitive(config),
            initial,
            target,
        })
    }

    /// Renders the view from `pose` and tracks into it, measuring nothing (the pre-motion).
    pub fn follow(&mut self, pose: &Pose2) -> Result<(), FrontendError> {
        self.push(pose).map(|_| ())
    }

    fn push(&mut self, pose: &Pose2) -> Result<Vec<Correspondence>, FrontendError> {
        let image = self.appearance.apply(self.renderer.render(pose));
        let found = self.frontend.push(&image)?;
        if self.frontend.matched() != self.initial.len() {
            (self.initial, self.target) = self.frontend.matched_pixels();
        }
        Ok(found)
    }

    /// Renders the view from `pose` and returns its correspondences with their ids, and the
    /// current pixels by id (for the record).
    pub fn observe(&mut self, pose: &Pose2) -> Result<Observed, FrontendError> {
        let found = self.push(pose)?;
        let mut pixels = vec![None; self.initial.len()];
        let mut out = Correspondences::default();
        out.fill(&found, &self.extraction, self.centre, Some(&mut pixels));
        Ok((out.triplets, out.sensitivities, pixels))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(gray: u8) -> GrayImage {
        GrayImage::from_pixel(200, 200, image::Luma([gray]))
    }

    #[test]
    fn the_camera_scales_brightness_and_adds_noise_of_the_given_spread() {
        let mut c = Config::default();
        let mut clean = Appearance::new(&c, 1.0);
        assert_eq!(clean.apply(flat(100)), flat(100));
        let mut darker = Appearance::new(&c, 0.8);
        assert_eq!(darker.apply(flat(100)), flat(80));
        c.sim.image_noise = 3.0;
        let noisy = Appearance::new(&c, 1.0).apply(flat(100));
        let values: Vec<f64> = noisy.pixels().map(|p| f64::from(p.0[0])).collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64;
        assert!((mean - 100.0).abs() < 0.1, "mean {mean}");
        // Rounding to whole gray levels adds 1/12 to the variance.
        assert!((var - 9.0 - 1.0 / 12.0).abs() < 0.3, "variance {var}");
        // The same seed gives the same noise; the next image other noise.
        let mut again = Appearance::new(&c, 1.0);
        let first = again.apply(flat(100));
        assert_eq!(first, noisy);
        assert_ne!(again.apply(flat(100)), noisy);
    }
}
