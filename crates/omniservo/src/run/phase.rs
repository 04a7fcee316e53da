//! Where a run is in its task, one name for every shell (the simulator's record, the ROS 2
//! status topic, a replay's rows).

use crate::control::{ControlOutput, Mode};

/// Where a run is: before its first frame, the straight drive, then the law's own steps —
/// the paper's step 1 and step 2 (§3), or ours: localize, align, drive, rotate
/// (docs/robust-law.md) — and how it ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Phase {
    /// No frame yet: the run starts at its first (the initial image).
    WaitingForStart,
    /// Driving straight ahead so that the current view leaves the initial one.
    Premotion,
    /// The paper's step 1: position, laws (15) and (16).
    Step1,
    /// The paper's step 2: orientation, law (18).
    Step2,
    /// The robust law has started but does not know where it is yet.
    Localize,
    Align,
    /// Driving to the target position (or backing onto it).
    Drive,
    Rotate,
    /// The law's stop rule fired.
    Done,
    /// Stopped for good, with a [`super::RunStop`].
    Stopped,
}

impl Phase {
    /// Every phase, in the order above.
    pub const ALL: [Phase; 10] = [
        Self::WaitingForStart,
        Self::Premotion,
        Self::Step1,
        Self::Step2,
        Self::Localize,
        Self::Align,
        Self::Drive,
        Self::Rotate,
        Self::Done,
        Self::Stopped,
    ];

    /// The phase a law's output puts the run in.
    pub fn of(out: &ControlOutput) -> Self {
        match out.mode {
            Mode::Decoupling | Mode::Bounded => Self::Step1,
            Mode::Orientation => Self::Step2,
            Mode::Done => Self::Done,
            Mode::Alignment => Self::Align,
            Mode::Translation => Self::Drive,
            _ if out.belief().is_none() => Self::Localize,
            Mode::Align => Self::Align,
            Mode::Drive | Mode::Straight | Mode::Posture => Self::Drive,
            Mode::Rotate => Self::Rotate,
        }
    }

    /// Whether the robot is being driven (the watchdog on frames is armed).
    pub fn is_moving(self) -> bool {
        !matches!(self, Self::WaitingForStart | Self::Done | Self::Stopped)
    }

    /// Whether the law is running (after the pre-motion, before the end).
    pub fn is_control(self) -> bool {
        self.is_moving() && self != Self::Premotion
    }

    /// The snake_case name status messages and records carry.
    pub fn name(self) -> &'static str {
        match self {
            Self::WaitingForStart => "waiting_for_start",
            Self::Premotion => "premotion",
            Self::Step1 => "step1",
            Self::Step2 => "step2",
            Self::Localize => "localize",
            Self::Align => "align",
            Self::Drive => "drive",
            Self::Rotate => "rotate",
            Self::Done => "done",
            Self::Stopped => "stopped",
        }
    }

    /// The phase a [`Phase::name`] names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_reads_back_to_its_phase() {
        for p in Phase::ALL {
            assert_eq!(Phase::from_name(p.name()), Some(p));
        }
        assert_eq!(Phase::from_name("hold"), None);
    }
}
