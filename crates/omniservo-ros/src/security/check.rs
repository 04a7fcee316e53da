//! An enclave's six files checked before DDS Security reads them, so that a node with a
//! missing or invalid enclave refuses to start with one line naming the file, instead of
//! DDS Security's error deep in its plugins.

use super::pki::{load_cert, load_key, read};
use super::settings::Enclave;
use super::SecurityError;
use openssl::asn1::Asn1Time;
use openssl::pkcs7::{Pkcs7, Pkcs7Flags};
use openssl::stack::Stack;
use openssl::x509::store::X509StoreBuilder;
use openssl::x509::X509;
use std::path::Path;

/// The files ROS 2 expects in an enclave (rmw_dds_common's names), each present and valid:
/// the identity signed by the identity CA, in force, matching its key; both documents
/// signed by the permissions CA.
pub fn check_enclave(e: &Enclave) -> Result<(), SecurityError> {
    let d = &e.dir;
    if !d.is_dir() {
        return Err(SecurityError::Missing(d.clone()));
    }
    let identity_ca = load_cert(&d.join("identity_ca.cert.pem"))?;
    let permissions_ca = load_cert(&d.join("permissions_ca.cert.pem"))?;
    let (cert_path, key_path) = (d.join("cert.pem"), d.join("key.pem"));
    let cert = load_cert(&cert_path)?;
    let key = load_key(&key_path)?;
    let invalid = |p: &Path, why: String| SecurityError::Invalid(p.into(), why);
    let ca_key = identity_ca.public_key()?;
    if !cert.verify(&ca_key).unwrap_or(false) {
        return Err(invalid(
            &cert_path,
            "not signed by the identity CA (identity_ca.cert.pem)".into(),
        ));
    }
    if !cert.public_key()?.public_eq(&key) {
        return Err(invalid(&key_path, "not the key of cert.pem".into()));
    }
    let now = Asn1Time::days_from_now(0)?;
    if cert.not_after() < now || cert.not_before() > now {
        return Err(invalid(
            &cert_path,
            format!(
                "not in force (valid {} to {})",
                cert.not_before(),
                cert.not_after()
            ),
        ));
    }
    for doc in ["governance.p7s", "permissions.p7s"] {
        verify_signed(&d.join(doc), &permissions_ca)?;
    }
    Ok(())
}

/// An S/MIME document signed by `ca`: its content, verified.
fn verify_signed(path: &Path, ca: &X509) -> Result<Vec<u8>, SecurityError> {
    let invalid = |why: &str| SecurityError::Invalid(path.into(), why.into());
    let (p7, content) =
        Pkcs7::from_smime(&read(path)?).map_err(|_| invalid("not an S/MIME signed document"))?;
    let content = content.ok_or_else(|| invalid("no signed content"))?;
    let mut store = X509StoreBuilder::new()?;
    store.add_cert(ca.clone())?;
    let store = store.build();
    let mut out = Vec::new();
    let chain: Stack<X509> = Stack::new()?;
    p7.verify(
        &chain,
        &store,
        Some(&content),
        Some(&mut out),
        Pkcs7Flags::TEXT,
    )
    .map_err(|_| invalid("not signed by the permissions CA (permissions_ca.cert.pem)"))?;
    Ok(out)
}
