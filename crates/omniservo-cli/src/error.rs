use omniservo_sim::ConfigError;
use thiserror::Error;

/// What can go wrong in a command: the user's input (exit 2) or the run itself (exit 1).
#[derive(Debug, Error)]
pub enum CliError {
    #[error("{0}")]
    BadInput(String),
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    pub const BAD_INPUT: u8 = 2;

    pub fn exit_code(&self) -> u8 {
        match self {
            Self::BadInput(_) => Self::BAD_INPUT,
            Self::Failed(_) => 1,
        }
    }

    pub fn bad(msg: impl Into<String>) -> Self {
        Self::BadInput(one_line(&msg.into()))
    }

    pub fn io(what: &str, e: impl std::fmt::Display) -> Self {
        Self::Failed(one_line(&format!("{what}: {e}")))
    }
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        Self::bad(e.to_string())
    }
}

/// Folds a message onto one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
