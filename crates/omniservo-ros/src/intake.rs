//! What became of every image the node took off the topic, for an operator to see and trust:
//! each one is answered (a command went out), superseded (a newer one came in the same poll:
//! a late image is worth nothing to a controller), another camera's (the topic has one
//! camera at a time), rejected (by its fault), or unanswered (by the phase the node was in);
//! beside it, what the stream did (publishers, sizes, stamps going back) and the command
//! latency over the last images (docs/ros2.md, "What to watch on the status topic").

use crate::convert::ImageError;
use serde::Serialize;
use std::collections::{BTreeMap, HashSet, VecDeque};
use std::time::{Duration, Instant};

/// How many of the last commands the latency quantiles cover.
const LATENCY_WINDOW: usize = 1000;

/// The camera's publisher silent this long gives the topic to another (a driver restarted
/// under a new identity); before that, another publisher's images are a second camera's,
/// and mixing two views would feed the law nonsense.
pub const CAMERA_HANDOVER: Duration = Duration::from_millis(500);

/// Why an image was turned away before the law saw it: the stable names of [`ImageError`].
fn rejection_kind(e: &ImageError) -> &'static str {
    match e {
        ImageError::Encoding(_) => "encoding",
        ImageError::Empty { .. } | ImageError::Step { .. } | ImageError::Size { .. } => "malformed",
        ImageError::Dimensions { .. } => "wrong_size",
        ImageError::Format(_) | ImageError::Decode { .. } => "undecodable",
    }
}

/// The `q` quantile of `v` (nearest rank; `v` is sorted in place); `None` when empty.
pub(crate) fn quantile(v: &mut [f64], q: f64) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    (!v.is_empty()).then(|| v[((v.len() - 1) as f64 * q).round() as usize])
}

/// The counts the status topic and the node's report carry. `received` is the sum of
/// `answered`, `superseded`, `other_camera`, every `rejected` and every `unanswered`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct IntakeCounts {
    pub received: u64,
    pub answered: u64,
    pub superseded: u64,
    /// Images of a publisher other than the camera's while the camera was alive.
    pub other_camera: u64,
    /// By fault: `encoding`, `malformed`, `wrong_size`, `undecodable`.
    pub rejected: BTreeMap<&'static str, u64>,
    /// By the node's phase when the image came (`idle` before a target, `done` after, …).
    pub unanswered: BTreeMap<&'static str, u64>,
    /// Distinct publishers seen on the image topic (a second camera, a restarted driver).
    pub publishers: usize,
    /// Times another publisher took over the topic after the camera's fell silent.
    pub camera_handovers: u64,
    /// Times the image size differed from the image before.
    pub size_changes: u64,
    /// Images stamped before the newest one already taken.
    pub stamps_back: u64,
    /// From taking an image off the topic to publishing its command, over the last
    /// commands (at most 1000), milliseconds.
    pub latency_ms_p50: Option<f64>,
    pub latency_ms_p99: Option<f64>,
}

/// The running tally behind [`IntakeCounts`].
#[derive(Debug, Default)]
pub struct Intake {
    counts: IntakeCounts,
    publishers: HashSet<Vec<u8>>,
    camera: Option<(Vec<u8>, Instant)>,
    last_size: Option<(u32, u32)>,
    newest_stamp: Option<f64>,
    latencies: VecDeque<f64>,
}

impl Intake {
    /// An image taken off the topic, from `publisher`, of `size` pixels, stamped `stamp`.
    pub fn received(&mut self, publisher: &[u8], size: (u32, u32), stamp: f64) {
        self.counts.received += 1;
        if !self.publishers.contains(publisher) {
            self.publishers.insert(publisher.to_vec());
            self.counts.publishers = self.publishers.len();
        }
        if self.last_size.is_some_and(|s| s != size) {
            self.counts.size_changes += 1;
        }
        self.last_size = Some(size);
        match self.newest_stamp {
            Some(newest) if stamp < newest => self.counts.stamps_back += 1,
            _ => self.newest_stamp = Some(stamp),
        }
    }

    /// Whether a received image from `publisher`, taken at `now`, is the camera's: the first
    /// publisher's, and that one's alone until it has been silent [`CAMERA_HANDOVER`].
    pub fn from_camera(&mut self, publisher: &[u8], now: Instant) -> bool {
        match &mut self.camera {
            Some((p, last)) if p.as_slice() == publisher => {
                *last = now;
                return true;
            }
            Some((_, last)) if now.saturating_duration_since(*last) < CAMERA_HANDOVER => {
                self.counts.other_camera += 1;
                return false;
            }
            Some(_) => self.counts.camera_handovers += 1,
            None => {}
        }
        self.camera = Some((publisher.to_vec(), now));
        true
    }

    /// A received image that a newer one replaced before the law saw it.
    pub fn superseded(&mut self) {
        self.counts.superseded += 1;
    }

    /// A received image turned away for `e`.
    pub fn rejected(&mut self, e: &ImageError) {
        *self.counts.rejected.entry(rejection_kind(e)).or_default() += 1;
    }

    /// A received image the law saw and answered with no command, in `phase`.
    pub fn unanswered(&mut self, phase: &'static str) {
        *self.counts.unanswered.entry(phase).or_default() += 1;
    }

    /// A received image answered by a command `latency_ms` after it was taken.
    pub fn answered(&mut self, latency_ms: f64) {
        self.counts.answered += 1;
        if self.latencies.len() == LATENCY_WINDOW {
            self.latencies.pop_front();
        }
        self.latencies.push_back(latency_ms);
    }

    /// The counts now, with the latency quantiles of the window.
    pub fn counts(&self) -> IntakeCounts {
        let mut window: Vec<f64> = self.latencies.iter().copied().collect();
        IntakeCounts {
            latency_ms_p50: quantile(&mut window, 0.5),
            latency_ms_p99: quantile(&mut window, 0.99),
            ..self.counts.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_received_image_is_accounted_for_once() {
        let mut i = Intake::default();
        let a = [1u8; 16];
        for k in 0..10 {
            i.received(&a, (8, 6), k as f64);
        }
        i.superseded();
        i.superseded();
        i.rejected(&ImageError::Encoding("yuv422".into()));
        i.rejected(&ImageError::Size { got: 3, want: 48 });
        i.rejected(&ImageError::Dimensions {
            got: (4, 3),
            want: (8, 6),
        });
        i.unanswered("idle");
        for ms in [3.0, 4.0, 5.0] {
            i.answered(ms);
        }
        let t0 = Instant::now();
        assert!(i.from_camera(&a, t0));
        assert!(!i.from_camera(&[2u8; 16], t0));
        let c = i.counts();
        let rejected: u64 = c.rejected.values().sum();
        let unanswered: u64 = c.unanswered.values().sum();
        let parts = c.answered + c.superseded + c.other_camera + rejected + unanswered;
        assert_eq!(c.received, parts);
        assert_eq!(c.other_camera, 1);
        assert_eq!(c.rejected["encoding"], 1);
        assert_eq!(c.rejected["malformed"], 1);
        assert_eq!(c.rejected["wrong_size"], 1);
        assert_eq!(c.unanswered["idle"], 1);
        assert_eq!((c.latency_ms_p50, c.latency_ms_p99), (Some(4.0), Some(5.0)));
    }

    #[test]
    fn a_second_publisher_a_new_size_and_a_stamp_going_back_are_seen() {
        let mut i = Intake::default();
        i.received(&[1; 16], (8, 6), 1.0);
        i.received(&[1; 16], (8, 6), 2.0);
        i.received(&[2; 16], (8, 6), 1.5);
        i.received(&[2; 16], (16, 12), 3.0);
        i.received(&[1; 16], (16, 12), 4.0);
        let c = i.counts();
        assert_eq!(c.publishers, 2);
        assert_eq!(c.size_changes, 1);
        assert_eq!(c.stamps_back, 1);
        assert_eq!(c.latency_ms_p50, None);
    }

    #[test]
    fn one_camera_holds_the_topic_until_it_falls_silent() {
        let mut i = Intake::default();
        let (camera, other) = ([1u8; 16], [2u8; 16]);
        let t0 = Instant::now();
        assert!(i.from_camera(&camera, t0));
        let soon = t0 + CAMERA_HANDOVER / 2;
        assert!(!i.from_camera(&other, soon), "a second camera");
        assert!(i.from_camera(&camera, soon));
        let later = soon + CAMERA_HANDOVER * 2;
        assert!(i.from_camera(&other, later), "the restarted driver");
        assert!(
            !i.from_camera(&camera, later),
            "the old identity is now the other"
        );
        let c = i.counts();
        assert_eq!((c.other_camera, c.camera_handovers), (2, 1));
    }

    #[test]
    fn the_latency_quantiles_cover_the_last_thousand_commands() {
        let mut i = Intake::default();
        for _ in 0..LATENCY_WINDOW {
            i.answered(100.0);
        }
        for k in 0..LATENCY_WINDOW {
            i.answered(k as f64 / 100.0);
        }
        let c = i.counts();
        assert!(c.latency_ms_p99.unwrap() < 10.0, "{c:?}");
        assert_eq!(c.answered, 2 * LATENCY_WINDOW as u64);
    }
}
