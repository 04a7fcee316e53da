//! Why the localizer could not start, or could not use a frame: typed, so that a sweep and
//! the status topic tell a wrong first geometry from a lost view.

use crate::observation::NoTensor;
use thiserror::Error;

/// A localizer's failure (carried by `ControlError::Localize`, kind `localize`).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LocalizeError {
    /// The first frame had no tensor to decompose, and why (`None`: none was given).
    #[error("no initial tensor: {}", .0.as_ref().map_or("none".to_string(), ToString::to_string))]
    NoInitialTensor(Option<NoTensor>),
    /// No geometry of the first tensor sees its bearings in front.
    #[error("the initial tensor fits no geometry")]
    NoGeometry,
    /// The best geometry's motion is not the drive's (the tensor's wrong root).
    #[error("the initial tensor's geometry disagrees with the motion driven")]
    WrongRoot,
    /// The first geometry puts the initial and first cameras at one place.
    #[error("no baseline between the initial and first images")]
    NoBaseline,
    /// The drive before the start is still shorter than the baseline it needs, metres.
    #[error("the drive so far, {driven_m:.2} m, is short of the {needed_m} m baseline")]
    ShortDrive { driven_m: f64, needed_m: f64 },
    /// No pose near the prediction fits the frame's bearings.
    #[error("no pose fits this frame")]
    NoPose,
    /// The belief stopped following the commands, or raced off, metres.
    #[error(
        "the images stopped following the motion (the belief moved {believed_m:.2} m while the \
         robot drove {driven_m:.2} m)"
    )]
    OffMotion { believed_m: f64, driven_m: f64 },
}
