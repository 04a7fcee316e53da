//! What RustDDS 0.15.1's DDS Security cannot carry, said before the node runs rather than
//! found when no image arrives (docs/ros2.md, "Securing the robot", known limits).

use super::check::signed_content;
use super::settings::Enclave;

/// The loopback MTU above which a secured datagram outgrows UDP: RustDDS fills a datagram up
/// to the interface's MTU, and the security wrapper adds its header and MAC on top, past
/// UDP's 65 507 bytes.
const SECURE_LOOPBACK_MTU: u32 = 65_000;

/// Warnings for `enclave` on this machine: payload encryption in its governance, and, on
/// the loopback interface alone, a loopback MTU too large for secured datagrams.
pub fn warnings(enclave: &Enclave, loopback_only: bool) -> Vec<String> {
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
    if loopback_only {
        let mtu = std::fs::read_to_string("/sys/class/net/lo/mtu")
            .ok()
            .and_then(|s| s.trim().parse::<u32>().ok());
        if let Some(mtu) = mtu.filter(|&m| m > SECURE_LOOPBACK_MTU) {
            w.push(format!(
                "loopback MTU {mtu}: secured images exceed UDP's datagram limit on it; set \
                 `ip link set lo mtu {SECURE_LOOPBACK_MTU}` or use a network interface"
            ));
        }
    }
    w
}
