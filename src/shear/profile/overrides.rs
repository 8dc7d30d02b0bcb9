//! `--set key.path=value` overrides, applied to the TOML table before it is read.

use super::error::{parse_error, ProfileError};
use super::keys::{not_a_table, section_keys, unknown_key, SCALARS};
use toml::{Table, Value};

/// Read an override's value as TOML, or as a bare string if it is not TOML.
fn override_value(raw: &str) -> Value {
    match toml::from_str::<Table>(&format!("v = {raw}")) {
        Ok(mut doc) if doc.len() == 1 => doc
            .remove("v")
            .unwrap_or_else(|| Value::String(raw.to_string())),
        _ => Value::String(raw.to_string()),
    }
}

pub(super) fn apply_override(table: &mut Table, spec: &str) -> Result<(), ProfileError> {
    let Some((key, raw)) = spec.split_once('=') else {
        return Err(parse_error(format!(
            "override `{spec}` is not key.path=value, e.g. drive.sigma_n_pa=25000"
        )));
    };
    let (key, value) = (key.trim(), override_value(raw.trim()));
    if SCALARS.contains(&key) {
        table.insert(key.to_string(), value);
        return Ok(());
    }
    let known = key
        .split_once('.')
        .filter(|(section, field)| section_keys(section).is_some_and(|keys| keys.contains(field)));
    let Some((section, field)) = known else {
        return Err(unknown_key(key, &format!(" in override `{spec}`")));
    };
    match table
        .entry(section)
        .or_insert_with(|| Value::Table(Table::new()))
    {
        Value::Table(t) => {
            t.insert(field.to_string(), value);
            Ok(())
        }
        other => Err(not_a_table(section, other)),
    }
}
