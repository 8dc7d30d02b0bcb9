//! `--set key.path=value` overrides, applied to the TOML table before it is read. There is
//! no list of keys here: an override of an unknown key is refused when the table is read,
//! like an unknown key in the file, and the error names the override.

use super::error::ProfileError;
use super::reader::unexpected;
use toml::{Table, Value};

/// An override as applied: the key path it set and how it was written.
pub(super) struct Override {
    pub(super) key: Vec<String>,
    pub(super) spec: String,
}

/// Read an override's value as TOML, or as a bare string if it is not TOML.
fn override_value(raw: &str) -> Value {
    match toml::from_str::<Table>(&format!("v = {raw}")) {
        Ok(mut doc) if doc.len() == 1 => doc
            .remove("v")
            .unwrap_or_else(|| Value::String(raw.to_string())),
        _ => Value::String(raw.to_string()),
    }
}

/// Set the one value `spec` (`key.path=value`) names, creating the tables on its path that
/// are absent. A whole table cannot be set, so a section is never replaced wholesale.
pub(super) fn apply_override(table: &mut Table, spec: &str) -> Result<Override, ProfileError> {
    let bad = |problem: &str| ProfileError::BadOverride {
        spec: spec.to_string(),
        problem: problem.to_string(),
    };
    let Some((key, raw)) = spec.split_once('=') else {
        return Err(bad("has no `=`"));
    };
    let key: Vec<String> = key.trim().split('.').map(str::to_string).collect();
    if key.iter().any(String::is_empty) {
        return Err(bad("has an empty key"));
    }
    let value = override_value(raw.trim());
    if value.is_table() {
        return Err(bad("sets a whole table, not one value"));
    }
    let (leaf, parents) = key.split_last().expect("split yields at least one part");
    let mut here = table;
    for (depth, part) in parents.iter().enumerate() {
        let next = here
            .entry(part.as_str())
            .or_insert_with(|| Value::Table(Table::new()));
        here = match next {
            Value::Table(t) => t,
            other => {
                return Err(ProfileError::CannotSet {
                    key: key.join("."),
                    parent: key[..=depth].join("."),
                    found: unexpected(other).to_string(),
                    spec: spec.to_string(),
                })
            }
        };
    }
    here.insert(leaf.clone(), value);
    Ok(Override {
        key,
        spec: spec.to_string(),
    })
}
