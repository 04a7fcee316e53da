//! Why a simulated run stopped early: the servo's own reasons, typed, and the few only the
//! simulator can see (the robot left the room, the loop never ended).

use omniservo::control::{ControlError, StopReason};
use omniservo::geometry::wrap_angle;
use omniservo::observation::FrontendError;
use omniservo::Pose2;

/// Why the loop stopped before the law was done.
#[derive(Debug, Clone, PartialEq)]
pub enum RunFailure {
    /// The rendered images could not be set up (the scene, the camera, the first match).
    Images(FrontendError),
    /// The servo refused the first frame after the pre-motion.
    Begin(ControlError),
    /// The servo's fail-safe stopped the robot.
    Stopped(StopReason),
    /// The robot's simulated state stopped being finite.
    NonFiniteState,
    /// The robot crossed a wall of the room at `t_s` seconds of control.
    LeftRoom { t_s: f64 },
    /// The law's horizon passed without it being done.
    NeverDone,
    /// A replayed robot's node stopped: its status topic's reason and cause.
    Node { kind: &'static str, reason: String },
    /// The law finished outside the success tolerances: where, with what the run saw of why.
    OutsideTolerance {
        position_m: f64,
        heading_deg: f64,
        /// The true pose where the paper's step 2 began.
        step2: Option<Pose2>,
        /// Where a law that localizes believed the robot was at the end.
        belief: Option<Pose2>,
    },
}

/// Beyond this heading at step 2's start (degrees) the target is nearly abeam, where the
/// paper's normalizing element T121 vanishes (docs/method.md, "Degeneracy").
const ABEAM_DEG: f64 = 80.0;

fn outside_tolerance(
    f: &mut std::fmt::Formatter<'_>,
    (position_m, heading_deg): (f64, f64),
    step2: Option<Pose2>,
    belief: Option<Pose2>,
) -> std::fmt::Result {
    write!(
        f,
        "the law finished {:.2} cm and {heading_deg:.2}° from the target",
        100.0 * position_m
    )?;
    if let Some(p) = step2 {
        let phi = wrap_angle(p.phi).to_degrees();
        write!(
            f,
            "; step 2 began {:.2} cm off, turned {phi:.1}°",
            100.0 * p.distance_to_origin()
        )?;
        if phi.abs() > ABEAM_DEG {
            f.write_str(" (the target nearly abeam, where the normalizing T121 vanishes)")?;
        }
    }
    if let Some(b) = belief {
        write!(
            f,
            "; it believed itself {:.2} cm and {:.2}° off",
            100.0 * b.distance_to_origin(),
            wrap_angle(b.phi).to_degrees().abs()
        )?;
    }
    Ok(())
}

impl std::fmt::Display for RunFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Images(e) => write!(f, "images: {e}"),
            Self::Begin(e) => write!(f, "initial tensor: {e}"),
            Self::Stopped(r) => r.fmt(f),
            Self::NonFiniteState => f.write_str("the robot state became non-finite"),
            Self::LeftRoom { t_s } => write!(f, "the robot left the room at t = {t_s:.2} s"),
            Self::NeverDone => f.write_str("the stop rule never fired"),
            Self::Node { reason, .. } => f.write_str(reason),
            Self::OutsideTolerance {
                position_m,
                heading_deg,
                step2,
                belief,
            } => outside_tolerance(f, (*position_m, *heading_deg), *step2, *belief),
        }
    }
}

impl RunFailure {
    /// A stable name of the cause, for grouping (a sweep's `failure_kind` column): `images`,
    /// `begin`, the fail-safe's [`StopReason::kind`], `non_finite_state`, `left_room`,
    /// `never_done`, `outside_tolerance`, or a replayed node's.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Images(_) => "images",
            Self::Begin(_) => "begin",
            Self::Stopped(r) => r.kind(),
            Self::NonFiniteState => "non_finite_state",
            Self::LeftRoom { .. } => "left_room",
            Self::NeverDone => "never_done",
            Self::Node { kind, .. } => kind,
            Self::OutsideTolerance { .. } => "outside_tolerance",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omniservo::control::Miss;

    /// The kinds are what sweeps group by: one per cause, whatever the numbers in the text.
    #[test]
    fn a_cause_keeps_its_kind_whatever_its_numbers() {
        let room = |t_s| RunFailure::LeftRoom { t_s };
        assert_eq!(room(1.0).kind(), room(96.25).kind());
        assert_eq!(
            room(96.25).to_string(),
            "the robot left the room at t = 96.25 s"
        );
        let stop = |misses| {
            RunFailure::Stopped(StopReason::Misses {
                miss: Miss::Control(ControlError::Localize(
                    omniservo::control::LocalizeError::NoPose,
                )),
                misses,
            })
        };
        assert_eq!(stop(3).kind(), "localize");
        assert_eq!(
            stop(101).to_string(),
            "control failed: cannot localize: no pose fits this frame (after 101 consecutive misses)"
        );
        assert_ne!(
            RunFailure::NeverDone.kind(),
            RunFailure::NonFiniteState.kind()
        );
    }
}
