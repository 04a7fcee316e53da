//! A repeat from "a frame arrived, stamped t" to "this command goes to the wheels": the
//! route's front end (each leg's features tracked from the key image it starts at) and the
//! method crate's [`Repeat`]. The simulator, the node and a replay run this one object.

use crate::join::{LegFit, View, Voters, CANDIDATES, MIN_INLIERS};
use crate::mask::{bearing, check_size, turned, Mask};
use crate::Route;
use image::GrayImage;
use omniservo::observation::FrontendError;
use omniservo::route::{Direction, Repeat, RepeatParams, RepeatStep, RouteError};
use omniservo::{Bearing, Camera, Pose2};
use omniservo_vision::frontend::{brightness_gain, with_gain};
use omniservo_vision::track::{LkParams, SequenceTracker};

/// The tracker of the leg being driven: which key image it started from.
#[derive(Debug, Clone)]
struct LegTrack {
    entry_key: usize,
    tracker: SequenceTracker,
    /// The leg's feature id of each tracked point.
    ids: Vec<usize>,
    /// The gain that brings this leg's frames to its key image's brightness (the light may
    /// have changed since teaching; tracking assumes it did not).
    gain: Option<f64>,
    /// Frames pushed, and whether the tracker started from one of this run's frames (a
    /// join) rather than from a key image with a turned guess.
    pushed: usize,
    from_view: bool,
}

/// The turn rates commanded over the last two frame intervals: a tracker predicts each
/// feature's next motion from its last, which a change of the commanded turn rate makes
/// wrong by the change (a turn in place reversed onto the path moved features 30 px the
/// other way, and a join 0.8 m off the route lost most of them).
#[derive(Debug, Clone, Copy, Default)]
struct Turns {
    /// The last frame's stamp and the interval before it, s.
    t_last: Option<f64>,
    dt_before: f64,
    /// Turn rate sent at the last frame (over the coming interval), and the one over the
    /// interval before it, rad/s.
    sent: f64,
    before: f64,
}

/// A change of the turn between frames below this is left to the tracker's own prediction,
/// rad.
const TURN_CHANGE_RAD: f64 = 0.01;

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
    /// Each leg's map (route order), for joining.
    maps: Vec<omniservo::route::LegMap>,
    /// Where corners are looked for, and the key images' voters, once a join asks.
    mask: Option<Mask>,
    voters: Option<Voters>,
    turns: Turns,
}

/// How a robot off the route found where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joined {
    /// The key image whose leg explained the view, and that leg (route order).
    pub key: usize,
    pub route_leg: usize,
    /// The pose resected from the leg's map, the route's frame.
    pub pose: Pose2,
    /// Features of the leg the view explained.
    pub inliers: usize,
}

/// Why a robot could not join the route.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JoinError {
    #[error(transparent)]
    Frame(#[from] FrontendError),
    #[error("not near the route: no key image's leg explains the view (the best, key image {key}, {inliers} features; {min} needed)")]
    NotFound {
        key: usize,
        inliers: usize,
        min: usize,
    },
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
            maps: geometry.maps,
            mask: None,
            voters: None,
            route,
            direction,
            camera,
            lk: LkParams::default(),
            repeat,
            track: None,
            seen: Vec::new(),
            turns: Turns::default(),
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

    /// The camera the run reads bearings through.
    pub fn camera(&self) -> &Camera {
        &self.camera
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
            let reference = self.route.key_images[key]
                .pixels()
                .map(|p| f64::from(p.0[0]));
            self.track = Some(LegTrack {
                entry_key: key,
                tracker,
                ids: (0..pixels.len()).collect(),
                gain: brightness_gain(image, reference),
                pushed: 0,
                from_view: false,
            });
        }
        self.expect_turn(t);
        let track = self.track.as_mut().expect("started above");
        track.pushed += 1;
        let current = match track.gain {
            Some(gain) => track.tracker.push(&with_gain(image, gain)),
            None => track.tracker.push(image),
        };
        self.seen.clear();
        for (id, p) in track.ids.iter().zip(current) {
            if let Some(b) = p.and_then(|p| bearing(&self.camera, &p)) {
                self.seen.push((*id, b));
            }
        }
        let step = self.repeat.frame(t, &self.seen);
        self.turned(t, step.command.omega);
        Ok(step)
    }

    /// Replaces the rotation in each tracked feature's predicted motion by the one the
    /// commanded turn rate makes over this interval, when the two differ.
    fn expect_turn(&mut self, t: f64) {
        let (Some(track), Some(t_last)) = (self.track.as_mut(), self.turns.t_last) else {
            return;
        };
        // A tracker started on a key image holds the key-to-view shift as its first motion.
        if track.pushed < 2 && !(track.from_view && track.pushed == 1) {
            return;
        }
        let now = self.turns.sent * (t - t_last).max(0.0);
        let before = self.turns.before * self.turns.dt_before;
        if (now - before).abs() < TURN_CHANGE_RAD {
            return;
        }
        let motion = track.tracker.motion();
        let guesses: Vec<_> = (track.tracker.current.iter().zip(motion))
            .map(|(p, &(shift, warp))| {
                let p = p.as_ref()?;
                let (s_now, w_now) = turned(&self.camera, p, now)?;
                let (s_before, w_before) = turned(&self.camera, p, before)?;
                let undo = w_before.try_inverse()?;
                Some((shift - s_before + s_now, w_now * undo * warp))
            })
            .collect();
        track.tracker.expect(&guesses);
    }

    /// Records the turn rate sent at the frame stamped `t`.
    fn turned(&mut self, t: f64, omega: f64) {
        let turns = &mut self.turns;
        turns.dt_before = turns.t_last.map_or(0.0, |last| (t - last).max(0.0));
        turns.before = turns.sent;
        turns.sent = omega;
        turns.t_last = Some(t);
    }

    /// Finds where on the route the robot is from `image` alone, and joins it there: the
    /// leg's features found in the image are tracked from it on. Then [`RouteRun::frame`]
    /// with the same image gives the first command.
    pub fn join(&mut self, image: &GrayImage) -> Result<Joined, JoinError> {
        check_size(&self.camera, image)?;
        let mask = self
            .mask
            .get_or_insert_with(|| Mask::new(&self.camera, self.lk.half_window as f64 + 4.0));
        let n = self.route.key_images.len();
        let route = &self.route;
        let camera = &self.camera;
        let voters = self.voters.get_or_insert_with(|| {
            // Each key image's features: those of the leg it starts, else of the one it ends.
            let pixels: Vec<Vec<_>> = (0..n)
                .map(|k| match route.legs.get(k) {
                    Some(leg) => leg.iter().map(|f| f.from).collect(),
                    None => route.legs[k - 1].iter().map(|f| f.to).collect(),
                })
                .collect();
            Voters::new(camera, &route.key_images, &pixels)
        });
        let view = View::new(image, &self.camera, mask);
        let order = voters.ranked(&view);
        let mut fits: Vec<LegFit> = Vec::new();
        for &key in order.iter().take(CANDIDATES) {
            // The legs either side of the key image, through their pixels in it.
            let sides = [
                (key.checked_sub(1), true),
                ((key + 1 < n).then_some(key), false),
            ];
            for (leg, to_side) in sides {
                let Some(leg) = leg else { continue };
                let pixels: Vec<_> = (self.route.legs[leg].iter())
                    .map(|f| if to_side { f.to } else { f.from })
                    .collect();
                let pose = self.route.file.key_images[key].pose;
                let image = &self.route.key_images[key];
                let map = &self.maps[leg].points;
                fits.extend(view.fit(&self.camera, image, key, pose, leg, &pixels, map));
            }
        }
        // The leg whose stretch of the path holds the pose found, if one does; else the fit
        // that explains most.
        let best = (fits.iter())
            .filter(|f| self.repeat.leg_of(&f.pose) == f.route_leg)
            .max_by_key(|f| f.inliers)
            .or_else(|| fits.iter().max_by_key(|f| f.inliers))
            .cloned();
        let Some(fit) = best else {
            return Err(JoinError::NotFound {
                key: order[0],
                inliers: 0,
                min: MIN_INLIERS,
            });
        };
        let pixels: Vec<_> = fit.seen.iter().map(|s| s.1).collect();
        self.track = Some(LegTrack {
            entry_key: self.repeat_entry(fit.route_leg),
            tracker: SequenceTracker::new(image, &pixels, self.lk),
            ids: fit.seen.iter().map(|s| s.0).collect(),
            gain: None,
            pushed: 0,
            from_view: true,
        });
        self.repeat.join(fit.pose, fit.route_leg);
        Ok(Joined {
            key: fit.key,
            route_leg: fit.route_leg,
            pose: fit.pose,
            inliers: fit.inliers,
        })
    }

    /// The key image a route leg starts from in this run's direction.
    fn repeat_entry(&self, route_leg: usize) -> usize {
        match self.direction {
            Direction::Forward => route_leg,
            Direction::Reverse => route_leg + 1,
        }
    }

    /// A period at `t` without a frame.
    pub fn missed(&mut self, t: f64) -> RepeatStep {
        self.seen.clear();
        let step = self.repeat.missed(t);
        // No frame: the features' last motion spans both intervals now; the prediction is
        // left to the tracker.
        self.turns = Turns::default();
        step
    }
}
