//! Why a profile could not be turned into a run: every variant names the dotted key, the
//! value where there is one, and what is allowed.

use std::path::{Path, PathBuf};

/// Why a profile could not be turned into a run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// The profile is not TOML; `message` is toml's, with the line, the column and a caret;
    /// `path` is the file's when the profile was [`load`](super::load)ed.
    #[error("profile error: {}{message}", in_file(.path))]
    Syntax {
        /// The file, if read from one.
        path: Option<PathBuf>,
        /// What went wrong.
        message: String,
    },

    /// A `--set` override that cannot be applied as written.
    #[error("profile error: override `{spec}` {problem}; write key.path=value, e.g. drive.sigma_n_pa=25000")]
    BadOverride {
        /// The override as given.
        spec: String,
        /// What is wrong with it.
        problem: String,
    },

    /// An override that would set a key inside a value that is not a table.
    #[error("profile error: cannot set `{key}` in override `{spec}`: `{parent}` holds {found}, not a table")]
    CannotSet {
        /// The dotted key.
        key: String,
        /// The table it is under.
        parent: String,
        /// What was found.
        found: String,
        /// The override as given.
        spec: String,
    },

    /// A key the profile does not have; `allowed` are the keys where it was written, and
    /// `suggestion` the one of them nearest the misspelt name (key or section), if any is
    /// near.
    #[error("profile error: unknown key `{key}`{}{}; allowed: {}", in_override(.set_by),
        did_you_mean(.suggestion), .allowed.join(", "))]
    UnknownKey {
        /// The dotted key.
        key: String,
        /// What is allowed.
        allowed: Vec<String>,
        /// The nearest allowed key, if close.
        suggestion: Option<String>,
        /// The override that wrote the key, if one did.
        set_by: Option<String>,
    },

    /// A key with no default that neither the profile nor an override sets.
    #[error("profile error: missing required key `{key}`: {}", how_to_set(.key))]
    MissingKey {
        /// The dotted key.
        key: String,
    },

    /// A section (or other table) written as a plain value; `allowed` are its keys.
    #[error("profile error: `{key}` must be a table ([{key}]), found {found}{}; its keys: {}",
        in_override(.set_by), .allowed.join(", "))]
    NotATable {
        /// The dotted key.
        key: String,
        /// What was found.
        found: String,
        /// What is allowed.
        allowed: Vec<String>,
        /// The override that set it, if one did.
        set_by: Option<String>,
    },

    /// A name that is not one of the choices the key allows.
    #[error("profile error: {key}: unknown value `{value}`{}; allowed: {}", in_override(.set_by),
        .allowed.join(", "))]
    UnknownValue {
        /// The dotted key.
        key: String,
        /// The value.
        value: String,
        /// What is allowed.
        allowed: Vec<String>,
        /// The override that set it, if one did.
        set_by: Option<String>,
    },

    /// A value of the wrong type, or one its type cannot hold: `found` says what was there
    /// ("invalid type: string \"abc\""), `expected` what the key takes ("f64").
    #[error("profile error: {key}: {found}, expected {expected}{}", after(.set_by))]
    WrongValue {
        /// The dotted key.
        key: String,
        /// What was found.
        found: String,
        /// What the key takes.
        expected: String,
        /// The override that set it, if one did.
        set_by: Option<String>,
    },

    /// Anything else the reader refused at `key`.
    #[error("profile error: {key}: {message}{}", after(.set_by))]
    Unreadable {
        /// The dotted key.
        key: String,
        /// What went wrong.
        message: String,
        /// The override that set it, if one did.
        set_by: Option<String>,
    },

    /// A value outside its allowed range.
    #[error("invalid {key} = {value}: allowed {allowed}")]
    Invalid {
        /// The dotted key.
        key: String,
        /// The value.
        value: String,
        /// What is allowed.
        allowed: String,
    },

    /// The profile file could not be read.
    #[error("cannot read profile {}: {message}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why it could not be read.
        message: String,
    },
}

impl ProfileError {
    /// A syntax error of text read from `path` names the file; any other error stays as it
    /// is.
    pub fn in_file(self, path: &Path) -> Self {
        match self {
            ProfileError::Syntax {
                path: None,
                message,
            } => ProfileError::Syntax {
                path: Some(path.to_path_buf()),
                message,
            },
            other => other,
        }
    }
}

fn in_file(path: &Option<PathBuf>) -> String {
    path.as_ref().map_or(String::new(), |p| {
        format!("{} is not valid TOML: ", p.display())
    })
}

fn did_you_mean(suggestion: &Option<String>) -> String {
    suggestion
        .as_ref()
        .map_or(String::new(), |name| format!(" (did you mean `{name}`?)"))
}

fn in_override(set_by: &Option<String>) -> String {
    set_by
        .as_ref()
        .map_or(String::new(), |spec| format!(" in override `{spec}`"))
}

/// The override at the end of a message that ends in its own words.
fn after(set_by: &Option<String>) -> String {
    set_by
        .as_ref()
        .map_or(String::new(), |spec| format!(" (in override `{spec}`)"))
}

fn how_to_set(key: &str) -> String {
    match key.rsplit_once('.') {
        Some((section, _)) => {
            format!("set it under [{section}] or override it with {key}=<value>")
        }
        None => format!("set it in the profile or override it with {key}=<value>"),
    }
}

impl From<ProfileError> for crate::error::Error {
    fn from(e: ProfileError) -> Self {
        crate::error::Error::caused("profile", e)
    }
}
