//! SROS2 on our nodes: which enclave a node runs in (SROS2's environment variables, or the
//! `--keystore`/`--enclave` flags), a check of its files before DDS Security reads them, and
//! a keystore written the way SROS2 writes one (docs/ros2.md, "Securing the robot").

mod check;
mod documents;
mod enclave;
mod keystore;
mod pki;
mod settings;

pub use check::check_enclave;
pub use documents::{governance_xml, permissions_xml, Grants};
pub use enclave::{create_enclave, EnclaveReport};
pub use keystore::{create_keystore, KeystoreReport};
pub use settings::{resolve, Enclave, Resolved, SecurityFlags, Strategy};

use std::path::PathBuf;
use thiserror::Error;

/// What goes wrong with security settings, a keystore or an enclave: each names the value or
/// the file at fault.
#[derive(Debug, Error, PartialEq)]
pub enum SecurityError {
    #[error("{name}={value}: must be {expected}")]
    Variable {
        name: &'static str,
        value: String,
        expected: &'static str,
    },
    #[error("security is enforced (ROS_SECURITY_STRATEGY=Enforce) but no keystore is given: set ROS_SECURITY_KEYSTORE or --keystore")]
    NoKeystore,
    #[error("enclave name '{0}': must be an absolute ROS name such as /omniservo/servo (letters, digits, '_', separated by '/')")]
    EnclaveName(String),
    #[error("{}: missing", .0.display())]
    Missing(PathBuf),
    #[error("{path}: {why}", path = .0.display(), why = .1)]
    Invalid(PathBuf, String),
    #[error("{path}: {why}", path = .0.display(), why = .1)]
    Io(PathBuf, String),
    #[error("{}: already a keystore (its CA would be replaced; remove it first)", .0.display())]
    KeystoreExists(PathBuf),
    #[error("{}: not a keystore (run `omniservo keystore create` first)", .0.display())]
    NotAKeystore(PathBuf),
    #[error("topic '{0}': {1}")]
    Topic(String, String),
    #[error("OpenSSL: {0}")]
    Crypto(String),
}

impl From<openssl::error::ErrorStack> for SecurityError {
    fn from(e: openssl::error::ErrorStack) -> Self {
        SecurityError::Crypto(e.to_string())
    }
}
