//! The keys, certificates and signatures of a keystore, as SROS2 makes them: ECDSA on
//! prime256v1 (DDS Security §9.3.1), SHA-256, ten years, and documents signed as S/MIME with a
//! detached PKCS#7 signature over the text (OpenSSL's `PKCS7_TEXT | PKCS7_DETACHED`).
//! OpenSSL is here already: RustDDS's security plugins link it.

use super::SecurityError;
use openssl::asn1::Asn1Time;
use openssl::bn::{BigNum, MsbOption};
use openssl::ec::{EcGroup, EcKey};
use openssl::hash::MessageDigest;
use openssl::nid::Nid;
use openssl::pkcs7::{Pkcs7, Pkcs7Flags};
use openssl::pkey::{PKey, Private};
use openssl::stack::Stack;
use openssl::x509::extension::BasicConstraints;
use openssl::x509::{X509Name, X509};
use std::path::Path;

/// Validity of every certificate, days (SROS2's).
const VALID_DAYS: u32 = 3650;

/// A fresh prime256v1 key.
pub fn new_key() -> Result<PKey<Private>, SecurityError> {
    let group = EcGroup::from_curve_name(Nid::X9_62_PRIME256V1)?;
    Ok(PKey::from_ec_key(EcKey::generate(&group)?)?)
}

/// Who signs a certificate: a CA's certificate and key, or nobody (self-signed).
pub struct Issuer<'a> {
    pub cert: &'a X509,
    pub key: &'a PKey<Private>,
}

/// A certificate for `key` named `CN=common_name`: a CA (critical basic constraints, path
/// length 1) when self-signed, else a leaf signed by `issuer`.
pub fn certificate(
    common_name: &str,
    key: &PKey<Private>,
    issuer: Option<&Issuer>,
) -> Result<X509, SecurityError> {
    let mut name = X509Name::builder()?;
    name.append_entry_by_nid(Nid::COMMONNAME, common_name)?;
    let name = name.build();
    let mut b = X509::builder()?;
    b.set_version(2)?;
    let mut serial = BigNum::new()?;
    serial.rand(159, MsbOption::MAYBE_ZERO, false)?;
    let serial = serial.to_asn1_integer()?;
    b.set_serial_number(&serial)?;
    b.set_subject_name(&name)?;
    b.set_issuer_name(issuer.map_or(&name, |i| i.cert.subject_name()))?;
    b.set_pubkey(key)?;
    let (from, to) = (
        Asn1Time::days_from_now(0)?,
        Asn1Time::days_from_now(VALID_DAYS)?,
    );
    b.set_not_before(&from)?;
    b.set_not_after(&to)?;
    let constraints = match issuer {
        None => BasicConstraints::new().critical().ca().pathlen(1).build()?,
        Some(_) => BasicConstraints::new().build()?,
    };
    b.append_extension(constraints)?;
    b.sign(issuer.map_or(key, |i| i.key), MessageDigest::sha256())?;
    Ok(b.build())
}

/// `content` signed by `signer` as an S/MIME document (multipart/signed, text/plain).
pub fn smime_sign(content: &[u8], signer: &Issuer) -> Result<Vec<u8>, SecurityError> {
    let flags = Pkcs7Flags::DETACHED | Pkcs7Flags::TEXT;
    let chain: Stack<X509> = Stack::new()?;
    let p7 = Pkcs7::sign(signer.cert, signer.key, &chain, content, flags)?;
    Ok(p7.to_smime(content, flags)?)
}

pub fn write(path: &Path, bytes: &[u8]) -> Result<(), SecurityError> {
    std::fs::write(path, bytes).map_err(|e| SecurityError::Io(path.into(), e.to_string()))
}

/// A private key file, written readable by its owner alone.
pub fn write_key(path: &Path, key: &PKey<Private>) -> Result<(), SecurityError> {
    write(path, &key.private_key_to_pem_pkcs8()?)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600))
            .map_err(|e| SecurityError::Io(path.into(), e.to_string()))?;
    }
    Ok(())
}

pub fn read(path: &Path) -> Result<Vec<u8>, SecurityError> {
    std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => SecurityError::Missing(path.into()),
        _ => SecurityError::Io(path.into(), e.to_string()),
    })
}

pub fn load_cert(path: &Path) -> Result<X509, SecurityError> {
    X509::from_pem(&read(path)?)
        .map_err(|_| SecurityError::Invalid(path.into(), "not a PEM X.509 certificate".into()))
}

pub fn load_key(path: &Path) -> Result<PKey<Private>, SecurityError> {
    PKey::private_key_from_pem(&read(path)?).map_err(|_| {
        SecurityError::Invalid(path.into(), "not an unencrypted PEM private key".into())
    })
}

/// `dst` pointing at `target` (relative, as SROS2 links them); a copy where links are not had.
pub fn link(target: &Path, dst: &Path) -> Result<(), SecurityError> {
    let io = |e: std::io::Error| SecurityError::Io(dst.into(), e.to_string());
    if dst.symlink_metadata().is_ok() {
        std::fs::remove_file(dst).map_err(io)?;
    }
    #[cfg(unix)]
    return std::os::unix::fs::symlink(target, dst).map_err(io);
    #[cfg(not(unix))]
    {
        let from = dst.parent().unwrap_or(Path::new(".")).join(target);
        std::fs::copy(from, dst).map(|_| ()).map_err(io)
    }
}
