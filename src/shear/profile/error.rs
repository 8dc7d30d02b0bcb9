//! Why a profile could not be turned into a run.

use std::fmt;
use std::path::PathBuf;

/// Why a profile could not be turned into a run.
#[derive(Clone, Debug, PartialEq)]
pub enum ProfileError {
    /// TOML syntax, an unknown or missing key, a malformed override, or a value of the
    /// wrong type; the message names the key where one is known.
    Parse { message: String },
    /// A value outside its allowed range.
    Invalid {
        key: String,
        value: String,
        allowed: String,
    },
    /// The profile file could not be read.
    Io { path: PathBuf, message: String },
}

impl fmt::Display for ProfileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProfileError::Parse { message } => write!(f, "profile error: {message}"),
            ProfileError::Invalid {
                key,
                value,
                allowed,
            } => write!(f, "invalid {key} = {value}: allowed {allowed}"),
            ProfileError::Io { path, message } => {
                write!(f, "cannot read profile {}: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for ProfileError {}

pub(super) fn parse_error(message: impl Into<String>) -> ProfileError {
    ProfileError::Parse {
        message: message.into(),
    }
}

impl From<ProfileError> for crate::error::Error {
    fn from(e: ProfileError) -> Self {
        crate::error::Error::Config(e.to_string())
    }
}
