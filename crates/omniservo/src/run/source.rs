//! What a frame gives a run, asked for only when the run needs it: a tracker follows every
//! frame, but the law reads only those after the pre-motion.

use crate::control::Measurement;
use crate::observation::FrontendError;

/// One frame as a shell hands it to [`super::Run::frame`].
pub trait FrameSource {
    /// Follows the frame without measuring it (during the pre-motion): a tracker keeps its
    /// features; a source with nothing to follow does nothing. `Err`: why it could not.
    fn track(&mut self) -> Result<(), FrontendError>;

    /// The frame's measurement for the law.
    fn measure(&mut self) -> Measurement<'_>;
}

/// A frame whose measurement is already in hand (bearings from a caller's own front end).
#[derive(Debug, Clone, Copy)]
pub struct Given<'a>(pub Measurement<'a>);

impl FrameSource for Given<'_> {
    fn track(&mut self) -> Result<(), FrontendError> {
        Ok(())
    }

    fn measure(&mut self) -> Measurement<'_> {
        self.0
    }
}
