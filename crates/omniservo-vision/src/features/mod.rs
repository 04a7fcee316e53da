//! Wide-baseline matching between two omnidirectional images: corners described by patches
//! aligned with the radial direction from the projection centre (a robot turning about its
//! vertical axis rotates the image about that centre, so these patches do not turn with it),
//! at several scales, matched with a ratio test and a mutual check. Wrong matches that pass
//! go to the robust estimator of the trifocal tensor over the three views.
//!
//! Written by hand: kornia-imgproc's ORB and SIFT orient patches by intensity, which on the
//! repetitive textures of a room is less stable than the radial direction the geometry gives
//! for free, and neither takes a valid-region mask.

mod describe;
mod epipolar;
mod matcher;
mod refine;

pub use describe::{describe, Descriptor, DescriptorParams};
pub use epipolar::{planar_motion, PlanarMotion};
pub use matcher::{match_features, Match, MatchParams};
pub use refine::refine_matches;
