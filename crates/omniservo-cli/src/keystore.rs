//! `omniservo keystore create|enclave` (feature `ros2`): SROS2 keystores without a ROS
//! installation; each prints what it wrote as JSON.

use crate::args::{KeystoreAction, KeystoreArgs};
use crate::error::CliError;
use crate::ros::{domain, print_json};
use omniservo_ros::security::{create_enclave, create_keystore, Grants};

pub fn run(a: &KeystoreArgs) -> Result<(), CliError> {
    let bad = |e: omniservo_ros::security::SecurityError| CliError::bad(e.to_string());
    match &a.action {
        KeystoreAction::Create { dir, domain: d } => {
            print_json(&create_keystore(dir, domain(*d)).map_err(bad)?)
        }
        KeystoreAction::Enclave {
            dir,
            name,
            domain: d,
            publish,
            subscribe,
            node,
        } => {
            let given = !(publish.is_empty() && subscribe.is_empty() && node.is_empty());
            let grants = match Grants::builtin(name) {
                Some(builtin) if !given => builtin,
                _ => Grants {
                    nodes: node.clone(),
                    publish: publish.clone(),
                    subscribe: subscribe.clone(),
                },
            };
            print_json(&create_enclave(dir, name, &grants, domain(*d)).map_err(bad)?)
        }
    }
}
