//! The crate's error type: every message names what was wrong and what is allowed.
//!
//! The layers below keep their own structured errors (`ProfileError`, `GeometryError`,
//! `VelocityGradientError`); they reach this type whole, as the [`Error::Caused`]
//! variant's source (a caller can `downcast_ref` it), so this module depends on none of
//! them.

use std::fmt;

/// A bagnold error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value outside its allowed range.
    #[error("invalid {field} = {value}: allowed {allowed}")]
    Invalid {
        /// The field, option or key.
        field: String,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// An inconsistent configuration.
    #[error("configuration error: {0}")]
    Config(String),
    /// The integration went unstable.
    #[error("simulation unstable: {0}")]
    Unstable(String),
    /// Reading or writing a file, or encoding a result, failed.
    #[error("i/o error: {0}")]
    Io(String),
    /// The results were written, but the stopping rule was not met (a run not steady at
    /// its largest strain, a target search out of trials).
    #[error("not converged: {0}")]
    NotConverged(String),
    /// A run stopped on SIGINT or SIGTERM, its checkpoint written: where it stopped and
    /// how to continue.
    #[error("interrupted at {0}")]
    Interrupted(String),
    /// A structured error of another part of the crate, with what was being done.
    #[error("{context}: {source}")]
    Caused {
        /// What was being done.
        context: &'static str,
        /// The structured error, kept whole.
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
}

impl Error {
    /// A value outside its allowed range.
    pub fn invalid(field: impl Into<String>, value: impl fmt::Display, allowed: &str) -> Self {
        Error::Invalid {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// `source`, kept whole, with what was being done when it happened.
    pub fn caused(
        context: &'static str,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Error::Caused {
            context,
            source: Box::new(source),
        }
    }
}

/// The command line's exit codes, one per class of failure.
pub mod exit {
    /// Bad input: a value out of range, an inconsistent or unreadable profile.
    pub const BAD_INPUT: i32 = 2;
    /// The simulation went unstable (non-finite state, overlap or energy growth).
    pub const UNSTABLE: i32 = 3;
    /// Results written, stopping rule not met.
    pub const NOT_CONVERGED: i32 = 4;
    /// A file could not be read or written.
    pub const IO: i32 = 5;
    /// Interrupted by SIGINT or SIGTERM (128 + SIGINT, the shell's convention).
    pub const INTERRUPTED: i32 = 130;
}

impl Error {
    /// The exit code of this error's class (see [`exit`]).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Invalid { .. } | Error::Config(_) | Error::Caused { .. } => exit::BAD_INPUT,
            Error::Unstable(_) => exit::UNSTABLE,
            Error::NotConverged(_) => exit::NOT_CONVERGED,
            Error::Io(_) => exit::IO,
            Error::Interrupted(_) => exit::INTERRUPTED,
        }
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e.to_string())
    }
}

/// bagnold's result type.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("inner problem")]
    struct Inner;

    #[test]
    fn a_caused_error_keeps_its_source() {
        let e = Error::caused("measurement sphere", Inner);
        assert_eq!(e.to_string(), "measurement sphere: inner problem");
        let src = std::error::Error::source(&e).expect("source");
        assert!(src.downcast_ref::<Inner>().is_some());
    }
}
