//! Error type: every message names what was wrong and what is allowed.

use std::fmt;

#[derive(Debug)]
pub enum Error {
    /// A value outside its allowed range.
    Invalid {
        field: String,
        value: String,
        allowed: String,
    },
    /// An inconsistent configuration.
    Config(String),
    /// The integration went unstable.
    Unstable(String),
    Io(String),
}

impl Error {
    pub fn invalid(field: impl Into<String>, value: impl fmt::Display, allowed: &str) -> Self {
        Error::Invalid {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Invalid {
                field,
                value,
                allowed,
            } => write!(f, "invalid {field} = {value}: allowed {allowed}"),
            Error::Config(m) => write!(f, "configuration error: {m}"),
            Error::Unstable(m) => write!(f, "simulation unstable: {m}"),
            Error::Io(m) => write!(f, "i/o error: {m}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e.to_string())
    }
}

pub type Result<T> = std::result::Result<T, Error>;
