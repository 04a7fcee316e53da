//! A repeat from "a frame arrived, stamped t" to "this command goes to the wheels": the
//! route's front end (each leg's features tracked from the key image it starts at) and the
//! method crate's [`Repeat`]. The simulator, the node and a replay run this one object.

use crate::mask::{bearing, check_size, turned};
use crate::Route;
use image::GrayImage;
use omniservo::observation::FrontendError;
use omniservo::route::{Direction, Repeat, RepeatParams, RepeatStep, RouteError};
use omniservo::{Bearing, Camera, Pose2};
use omniservo_vision::track::{LkParams, SequenceTracker};

/// The tracker of the leg being driven: which key image it started from.
#[derive(Debug, Clone)]
struct LegTrack {
    entry_key: usize,
    tracker: SequenceTracker,
}

/// A repeat of a route through images; see the module documentation.
#[derive(Debug, Clone)]
pub struct RouteRun {
    route: Route,
    direction: Direction,
    camera: Camera,
    lk: LkParams,
    repeat: Repeat,
    track: Option<LegTrack>,
    seen: Vec<(usize, Bearing)>,
}

impl RouteRun {
    /// A repeat of `route` in `direction` through the believed `camera`, the robot believed
    /// at `start` in the route's frame (the key image it starts on, when it starts on one).
    pub fn new(
        route: Route,
        direction: Direction,
        camera: Camera,
        start: Pose2,
        params: RepeatParams,
    ) -> Result<Self, RouteError> {
        let geometry = route.geometry(&camera)?;
        let repeat = Repeat::new(&geometry, direction, start, params)?;
        Ok(Self {
            route,
            direction,
            camera,
            lk: LkParams::default(),
            repeat,
            track: None,
            seen: Vec::new(),
        })
    }

    /// The route's start in the order of travel: where a repeat from the route's end
    /// begins (the first key image forwards, the last backwards).
    pub fn start_of(route: &Route, direction: Direction) -> Pose2 {
        let keys = &route.file.key_images;
        match direction {
            Direction::Forward => keys[0].pose,
            Direction::Reverse => keys[keys.len() - 1].pose,
        }
    }

    pub fn repeat(&self) -> &Repeat {
        &self.repeat
    }

    pub fn route(&self) -> &Route {
        &self.route
    }

    /// The route's leg the robot is on (route order).
    fn route_leg(&self, entry_key: usize) -> usize {
        match self.direction {
            Direction::Forward => entry_key,
            Direction::Reverse => entry_key - 1,
        }
    }

    /// Features of the current leg tracked into the last frame.
    pub fn tracked(&self) -> usize {
        self.seen.len()
    }

    /// The frame stamped `t`: its features tracked (from the leg's entry key image when the
    /// leg is new), then the repeat's period.
    pub fn frame(&mut self, t: f64, image: &GrayImage) -> Result<RepeatStep, FrontendError> {
        check_size(&self.camera, image)?;
        let key = self.repeat.entry_key();
        if self.track.as_ref().is_none_or(|tr| tr.entry_key != key) {
            let leg = self.route_leg(key);
            let pixels = self.route.entry_pixels(leg, self.direction);
            let mut tracker = SequenceTracker::new(&self.route.key_images[key], &pixels, self.lk);
            // The view is the key image's turned by the believed heading's difference (the
            // robot is near the key image, but may face another way: backwards, π).
            let dphi = self.repeat.belief().phi - self.route.file.key_images[key].pose.phi;
            let guesses: Vec<_> = (pixels.iter())
                .map(|p| turned(&self.camera, p, dphi))
                .collect();
            tracker.expect(&guesses);
            self.track = Some(LegTrack {
                entry_key: key,
                tracker,
            });
        }
        let track = self.track.as_mut().expect("started above");
        let current = track.tracker.push(image);
        self.seen.clear();
        for (id, p) in current.iter().enumerate() {
            if let Some(b) = p.and_then(|p| bearing(&self.camera, &p)) {
                self.seen.push((id, b));
            }
        }
        Ok(self.repeat.frame(t, &self.seen))
    }

    /// A period at `t` without a frame.
    pub fn missed(&mut self, t: f64) -> RepeatStep {
        self.seen.clear();
        self.repeat.missed(t)
    }
}
