//! `omniservo keystore create DIR`: a keystore in SROS2's layout (`ros2 security
//! create_keystore`): one CA serving as identity and permissions CA, and the domain's
//! governance, signed.
//!
//! ```text
//! DIR/public/ca.cert.pem      identity_ca.cert.pem, permissions_ca.cert.pem -> ca.cert.pem
//! DIR/private/ca.key.pem      identity_ca.key.pem,  permissions_ca.key.pem  -> ca.key.pem
//! DIR/enclaves/governance.xml governance.p7s (signed by the permissions CA)
//! ```

use super::documents::governance_xml;
use super::pki::{self, Issuer};
use super::SecurityError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The CA's common name (SROS2 names its CA `sros2CA`).
const CA_NAME: &str = "omniservoCA";

/// What `create_keystore` wrote.
#[derive(Debug, Clone, Serialize)]
pub struct KeystoreReport {
    pub keystore: PathBuf,
    pub domain: u16,
    pub ca: String,
    pub files: Vec<PathBuf>,
}

/// Whether `dir` holds a keystore (SROS2's test: both CAs' certificates and keys and the
/// signed governance).
pub fn is_keystore(dir: &Path) -> bool {
    [
        "public/permissions_ca.cert.pem",
        "public/identity_ca.cert.pem",
        "private/permissions_ca.key.pem",
        "private/identity_ca.key.pem",
        "enclaves/governance.p7s",
    ]
    .iter()
    .all(|f| dir.join(f).is_file())
}

/// A new keystore in `dir` for ROS domain `domain`; an existing one is refused (its CA would
/// be lost, and every enclave with it).
pub fn create_keystore(dir: &Path, domain: u16) -> Result<KeystoreReport, SecurityError> {
    if is_keystore(dir) {
        return Err(SecurityError::KeystoreExists(dir.into()));
    }
    for sub in ["public", "private", "enclaves"] {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).map_err(|e| SecurityError::Io(d.clone(), e.to_string()))?;
    }
    let key = pki::new_key()?;
    let cert = pki::certificate(CA_NAME, &key, None)?;
    let (cert_path, key_path) = (
        dir.join("public/ca.cert.pem"),
        dir.join("private/ca.key.pem"),
    );
    pki::write(&cert_path, &cert.to_pem()?)?;
    pki::write_key(&key_path, &key)?;
    for role in ["identity_ca", "permissions_ca"] {
        pki::link(
            Path::new("ca.cert.pem"),
            &dir.join(format!("public/{role}.cert.pem")),
        )?;
        pki::link(
            Path::new("ca.key.pem"),
            &dir.join(format!("private/{role}.key.pem")),
        )?;
    }
    let governance = governance_xml(domain);
    let (xml, p7s) = (
        dir.join("enclaves/governance.xml"),
        dir.join("enclaves/governance.p7s"),
    );
    pki::write(&xml, governance.as_bytes())?;
    let signer = Issuer {
        cert: &cert,
        key: &key,
    };
    pki::write(&p7s, &pki::smime_sign(governance.as_bytes(), &signer)?)?;
    Ok(KeystoreReport {
        keystore: dir.into(),
        domain,
        ca: format!("CN={CA_NAME}"),
        files: vec![cert_path, key_path, xml, p7s],
    })
}
