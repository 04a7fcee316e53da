//! `omniservo keystore enclave DIR NAME`: an enclave in SROS2's layout (`ros2 security
//! create_enclave`): an identity signed by the keystore's identity CA, and permissions
//! granting exactly the enclave's topics, signed by its permissions CA.
//!
//! ```text
//! DIR/enclaves/NAME/cert.pem, key.pem            the identity, CN=NAME
//! DIR/enclaves/NAME/permissions.xml, .p7s        the grants, signed
//! DIR/enclaves/NAME/identity_ca.cert.pem, permissions_ca.cert.pem, governance.p7s  (links)
//! ```

use super::documents::{permissions_xml, Grants};
use super::keystore::is_keystore;
use super::pki::{self, Issuer};
use super::settings::Enclave;
use super::SecurityError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What `create_enclave` wrote.
#[derive(Debug, Clone, Serialize)]
pub struct EnclaveReport {
    pub enclave: String,
    pub dir: PathBuf,
    pub domain: u16,
    /// A new identity was made (an existing `cert.pem`/`key.pem` is kept, as SROS2 does).
    pub new_identity: bool,
    pub grants: GrantsReport,
}

#[derive(Debug, Clone, Serialize)]
pub struct GrantsReport {
    pub nodes: Vec<String>,
    pub publish: Vec<String>,
    pub subscribe: Vec<String>,
}

/// Enclave `name` in `keystore`, on `domain`, with `grants`.
pub fn create_enclave(
    keystore: &Path,
    name: &str,
    grants: &Grants,
    domain: u16,
) -> Result<EnclaveReport, SecurityError> {
    if !is_keystore(keystore) {
        return Err(SecurityError::NotAKeystore(keystore.into()));
    }
    let enclave = Enclave::new(keystore.into(), name)?;
    let dir = &enclave.dir;
    std::fs::create_dir_all(dir).map_err(|e| SecurityError::Io(dir.clone(), e.to_string()))?;
    let up = relative_root(keystore, dir);
    for f in ["identity_ca.cert.pem", "permissions_ca.cert.pem"] {
        pki::link(&up.join("public").join(f), &dir.join(f))?;
    }
    pki::link(
        &up.join("enclaves/governance.p7s"),
        &dir.join("governance.p7s"),
    )?;

    let (cert_path, key_path) = (dir.join("cert.pem"), dir.join("key.pem"));
    let new_identity = !(cert_path.is_file() && key_path.is_file());
    if new_identity {
        let ca_cert = pki::load_cert(&keystore.join("public/identity_ca.cert.pem"))?;
        let ca_key = pki::load_key(&keystore.join("private/identity_ca.key.pem"))?;
        let key = pki::new_key()?;
        let issuer = Issuer {
            cert: &ca_cert,
            key: &ca_key,
        };
        let cert = pki::certificate(name, &key, Some(&issuer))?;
        pki::write_key(&key_path, &key)?;
        pki::write(&cert_path, &cert.to_pem()?)?;
    }

    let now = chrono::Utc::now();
    let stamp = |t: chrono::DateTime<chrono::Utc>| t.format("%Y-%m-%dT%H:%M:%S").to_string();
    let xml = permissions_xml(
        name,
        domain,
        grants,
        &stamp(now),
        &stamp(now + chrono::Duration::days(3650)),
    )?;
    let perm_cert = pki::load_cert(&keystore.join("public/permissions_ca.cert.pem"))?;
    let perm_key = pki::load_key(&keystore.join("private/permissions_ca.key.pem"))?;
    let signer = Issuer {
        cert: &perm_cert,
        key: &perm_key,
    };
    pki::write(&dir.join("permissions.xml"), xml.as_bytes())?;
    pki::write(
        &dir.join("permissions.p7s"),
        &pki::smime_sign(xml.as_bytes(), &signer)?,
    )?;
    Ok(EnclaveReport {
        enclave: name.into(),
        dir: dir.clone(),
        domain,
        new_identity,
        grants: GrantsReport {
            nodes: grants.nodes.clone(),
            publish: grants.publish.clone(),
            subscribe: grants.subscribe.clone(),
        },
    })
}

/// From an enclave directory back up to the keystore's root, as `../..`.
fn relative_root(keystore: &Path, dir: &Path) -> PathBuf {
    let depth = dir
        .strip_prefix(keystore)
        .map_or(0, |r| r.components().count());
    (0..depth).map(|_| "..").collect()
}
