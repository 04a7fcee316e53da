//! The keys of configurations written before the `[robot]` table, and their new places: an
//! old file fails in one line that says where its key went, never runs with it ignored.

use crate::RobotConfigError;

/// Old key (a dotted path) → its place now; the first match is reported, so a table's more
/// specific keys come before it.
const MOVED: [(&str, &str); 13] = [
    ("law.saturation", "robot.limits"),
    ("law", "robot.paper"),
    ("robust", "robot.robust"),
    ("failsafe", "robot.failsafe"),
    ("sim.controller", "robot.law"),
    ("sim.estimator", "robot.estimator"),
    ("sim.msac", "robot.msac"),
    ("sim.premotion", "robot.premotion"),
    ("sim.camera", "robot.camera.preset"),
    ("sim.camera_model", "robot.camera.model"),
    ("sim.calibration", "robot.camera.calibration"),
    ("sim.mount", "robot.camera.mount"),
    ("robot.paper.saturation", "robot.limits"),
];

/// The first key of `doc` that has moved, as an error naming its new place. `sim.phi1 =
/// "estimated"` moved too: estimating φ1 is the robot's law, not the simulator's.
pub fn check_moved(doc: &toml::Table) -> Result<(), RobotConfigError> {
    for (old, new) in MOVED {
        if lookup(doc, old).is_some() {
            return Err(RobotConfigError::Moved {
                old: old.to_string(),
                new,
            });
        }
    }
    if lookup(doc, "sim.phi1").and_then(toml::Value::as_str) == Some("estimated") {
        return Err(RobotConfigError::Moved {
            old: "sim.phi1 = \"estimated\"".into(),
            new: "robot.phi1 = \"estimated\"",
        });
    }
    Ok(())
}

fn lookup<'a>(doc: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut keys = path.split('.');
    let mut value = doc.get(keys.next()?)?;
    for key in keys {
        value = value.as_table()?.get(key)?;
    }
    Some(value)
}
