//! Which enclave a node runs in, from SROS2's environment variables as rcl reads them and from
//! our flags: `ROS_SECURITY_ENABLE`, `ROS_SECURITY_STRATEGY`, `ROS_SECURITY_KEYSTORE`,
//! `ROS_SECURITY_ENCLAVE_OVERRIDE`, `--keystore`, `--enclave`.
//!
//! Decisions (docs/ros2.md, "Securing the robot"): a value rcl would silently read as "off"
//! (`ROS_SECURITY_ENABLE=TRUE`, a misspelt strategy) is refused instead, so that a typo never
//! runs a robot unprotected; `--keystore` or `--enclave` switch security on as
//! `ROS_SECURITY_ENABLE=true` does, and enforce it unless `ROS_SECURITY_STRATEGY=Permissive` is
//! set; `ROS_SECURITY_ENCLAVE_OVERRIDE` wins over `--enclave`, as it wins over rcl's
//! `--enclave` argument.

use super::check::check_enclave;
use super::SecurityError;
use std::path::PathBuf;

/// What a node does when its enclave is missing or invalid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Refuse to start (SROS2's `Enforce`).
    Enforce,
    /// Run without security, saying so (SROS2's `Permissive`, rcl's default).
    Permissive,
}

/// The security flags of a node's command line.
#[derive(Debug, Clone, Default)]
pub struct SecurityFlags {
    pub keystore: Option<PathBuf>,
    pub enclave: Option<String>,
}

/// An enclave a node runs in: its keystore, its name and its directory of six files.
#[derive(Debug, Clone, PartialEq)]
pub struct Enclave {
    pub keystore: PathBuf,
    pub name: String,
    pub dir: PathBuf,
}

impl Enclave {
    /// The enclave `name` of `keystore`: `keystore/enclaves/<name>` (SROS2's layout).
    pub fn new(keystore: PathBuf, name: &str) -> Result<Self, SecurityError> {
        validate_name(name)?;
        let dir = keystore.join("enclaves").join(name.trim_start_matches('/'));
        Ok(Self {
            keystore,
            name: name.to_string(),
            dir,
        })
    }
}

/// The outcome: the enclave to run in (none: security off), and a warning when `Permissive`
/// let the node run without the enclave it was given.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    pub enclave: Option<Enclave>,
    pub warning: Option<String>,
}

/// The node's enclave from the flags and the environment (`env` looks a variable up),
/// `default_enclave` when neither names one; its files checked ([`check_enclave`]).
pub fn resolve(
    flags: &SecurityFlags,
    env: impl Fn(&str) -> Option<String>,
    default_enclave: &str,
) -> Result<Resolved, SecurityError> {
    let by_flags = flags.keystore.is_some() || flags.enclave.is_some();
    let enabled = by_flags || enable(env("ROS_SECURITY_ENABLE"))?;
    let strategy = match strategy(env("ROS_SECURITY_STRATEGY"))? {
        Some(s) => s,
        None if by_flags => Strategy::Enforce,
        None => Strategy::Permissive,
    };
    if !enabled {
        return Ok(Resolved {
            enclave: None,
            warning: None,
        });
    }
    let name = env("ROS_SECURITY_ENCLAVE_OVERRIDE")
        .filter(|s| !s.is_empty())
        .or_else(|| flags.enclave.clone())
        .unwrap_or_else(|| default_enclave.to_string());
    let keystore = flags.keystore.clone().or_else(|| {
        env("ROS_SECURITY_KEYSTORE")
            .filter(|s| !s.is_empty())
            .map(PathBuf::from)
    });
    let found = keystore
        .ok_or(SecurityError::NoKeystore)
        .and_then(|k| Enclave::new(k, &name))
        .and_then(|e| check_enclave(&e).map(|()| e));
    match (found, strategy) {
        (Ok(e), _) => Ok(Resolved {
            enclave: Some(e),
            warning: None,
        }),
        (Err(e), Strategy::Enforce) => Err(e),
        (Err(e), Strategy::Permissive) => Ok(Resolved {
            enclave: None,
            warning: Some(format!(
                "running WITHOUT security (ROS_SECURITY_STRATEGY=Permissive): {e}"
            )),
        }),
    }
}

fn enable(v: Option<String>) -> Result<bool, SecurityError> {
    match v.as_deref() {
        None | Some("") | Some("false") => Ok(false),
        Some("true") => Ok(true),
        Some(other) => Err(SecurityError::Variable {
            name: "ROS_SECURITY_ENABLE",
            value: other.into(),
            expected: "true or false",
        }),
    }
}

fn strategy(v: Option<String>) -> Result<Option<Strategy>, SecurityError> {
    match v.as_deref() {
        None | Some("") => Ok(None),
        Some("Enforce") => Ok(Some(Strategy::Enforce)),
        Some("Permissive") => Ok(Some(Strategy::Permissive)),
        Some(other) => Err(SecurityError::Variable {
            name: "ROS_SECURITY_STRATEGY",
            value: other.into(),
            expected: "Enforce or Permissive",
        }),
    }
}

/// An enclave name is an absolute ROS namespace: `/`, or `/`-separated tokens of letters,
/// digits and `_`, none starting with a digit.
pub(crate) fn validate_name(name: &str) -> Result<(), SecurityError> {
    let bad = || SecurityError::EnclaveName(name.to_string());
    let rest = name.strip_prefix('/').ok_or_else(bad)?;
    if rest.is_empty() {
        return Ok(());
    }
    for token in rest.split('/') {
        let first = token.chars().next().ok_or_else(bad)?;
        let ok =
            !first.is_ascii_digit() && token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok {
            return Err(bad());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(vars: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn security_is_off_unless_asked_for() {
        let r = resolve(&SecurityFlags::default(), env(&[]), "/omniservo/servo").unwrap();
        assert_eq!(r.enclave, None);
        let r = resolve(
            &SecurityFlags::default(),
            env(&[
                ("ROS_SECURITY_ENABLE", "false"),
                ("ROS_SECURITY_KEYSTORE", "/x"),
            ]),
            "/a",
        )
        .unwrap();
        assert_eq!(r.enclave, None);
    }

    #[test]
    fn values_rcl_would_read_as_off_are_refused() {
        let e = resolve(
            &SecurityFlags::default(),
            env(&[("ROS_SECURITY_ENABLE", "TRUE")]),
            "/a",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "ROS_SECURITY_ENABLE=TRUE: must be true or false"
        );
        let e = resolve(
            &SecurityFlags::default(),
            env(&[("ROS_SECURITY_STRATEGY", "enforce")]),
            "/a",
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("ROS_SECURITY_STRATEGY=enforce"),
            "{e}"
        );
    }

    #[test]
    fn enforce_without_a_keystore_is_refused_and_permissive_warns() {
        let on = [
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
        ];
        let e = resolve(&SecurityFlags::default(), env(&on), "/a").unwrap_err();
        assert_eq!(e, SecurityError::NoKeystore);
        let r = resolve(
            &SecurityFlags::default(),
            env(&[("ROS_SECURITY_ENABLE", "true")]),
            "/a",
        )
        .unwrap();
        assert_eq!(r.enclave, None);
        assert!(r.warning.unwrap().contains("WITHOUT security"));
    }

    #[test]
    fn flags_enforce_and_the_override_names_the_enclave() {
        let flags = SecurityFlags {
            keystore: Some("/nonexistent-keystore".into()),
            enclave: Some("/omniservo/mine".into()),
        };
        let e = resolve(&flags, env(&[]), "/omniservo/servo").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("/nonexistent-keystore/enclaves/omniservo/mine"),
            "{e}"
        );
        let e = resolve(
            &flags,
            env(&[("ROS_SECURITY_ENCLAVE_OVERRIDE", "/other")]),
            "/omniservo/servo",
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("/nonexistent-keystore/enclaves/other"),
            "{e}"
        );
    }

    #[test]
    fn enclave_names_are_absolute_ros_names() {
        for good in ["/", "/omniservo/servo", "/a_1/b"] {
            assert_eq!(validate_name(good), Ok(()), "{good}");
        }
        for bad in ["", "omniservo", "/a//b", "/1a", "/a/", "/a b", "/../x"] {
            assert!(validate_name(bad).is_err(), "{bad}");
        }
    }
}
