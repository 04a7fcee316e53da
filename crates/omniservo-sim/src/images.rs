//! `measure = "images"`: the current view rendered at every control period and passed
//! through the image front end (matching, tracking, target refinement); no simulator
//! correspondence is used. Bearings come from the pixels through the believed camera.

use crate::config::Config;
use nalgebra::Point2;
use omniservo::{Bearing, BearingTriplet, Pose2, UnifiedCamera};
use omniservo_vision::frontend::{Frontend, FrontendParams};
use omniservo_vision::render::Slab;
use omniservo_vision::{RenderedScene, Renderer, Room3};

/// One period's correspondences (with feature ids) and the current pixels by id.
pub type Observed = (Vec<(usize, BearingTriplet)>, Vec<Option<Point2<f64>>>);

/// Rendered pictures and the front end that reads them.
pub struct ImageSource {
    renderer: Renderer,
    extraction: UnifiedCamera,
    frontend: Frontend,
    /// Pixels of the matched features in the initial and target images (ids in order).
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
    }
}

impl ImageSource {
    /// Renders the target (at the origin) and initial images and matches them.
    pub fn new(config: &Config, start: Pose2) -> Result<Self, String> {
        let sim = &config.sim;
        let mut renderer = Renderer::new(RenderedScene {
            room: room3(config),
            camera: sim.camera(),
            camera_height: sim.camera_height,
        });
        renderer.samples = sim.render_samples;
        let extraction = sim.faults.believed_camera(&sim.camera());
        let target = renderer.render(&Pose2::ORIGIN);
        let initial = renderer.render(&start);
        let frontend = Frontend::new(&target, &initial, &extraction, FrontendParams::default())
            .map_err(|e| format!("images: {e}"))?;
        let (initial, target) = frontend.matched_pixels();
        Ok(Self {
            renderer,
            extraction,
            frontend,
            initial,
            target,
        })
    }

    /// Renders the view from `pose` and returns its correspondences with their ids, and the
    /// current pixels by id (for the record).
    pub fn observe(&mut self, pose: &Pose2) -> Result<Observed, String> {
        let image = self.renderer.render(pose);
        let found = self.frontend.push(&image).map_err(|e| e.to_string())?;
        let mut pixels = vec![None; self.initial.len()];
        let b = |p: &Point2<f64>| Bearing::from_pixel(&self.extraction, p);
        let triplets = found
            .iter()
            .filter_map(|c| {
                pixels[c.id] = Some(c.current);
                let t = BearingTriplet::new(b(&c.initial)?, b(&c.current)?, b(&c.target)?);
                Some((c.id, t))
            })
            .collect();
        Ok((triplets, pixels))
    }
}
