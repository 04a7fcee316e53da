//! What RustDDS 0.15.1's DDS Security cannot carry, said before the node runs rather than
//! found when no image arrives (docs/ros2.md, "Securing the robot", known limits).

use super::check::signed_content;
use super::settings::Enclave;

/// Warnings for `enclave`: payload encryption in its governance.
pub fn warnings(enclave: &Enclave) -> Vec<String> {
    let mut w = Vec::new();
    let governance = enclave.dir.join("governance.p7s");
    if let Ok(text) = signed_content(&governance) {
        if String::from_utf8_lossy(&text).contains("<data_protection_kind>ENCRYPT") {
            w.push(format!(
                "{}: data_protection_kind ENCRYPT (SROS2's default): RustDDS drops every \
                 fragmented sample (camera images) under it; `omniservo keystore create` \
                 writes a governance that encrypts the submessage alone",
                governance.display()
            ));
        }
    }
    w
}
