//! Reading the (overridden) table into a [`Profile`]: `serde_path_to_error` places each
//! problem the [`reader`](super::reader) reports at its dotted key, and the override that
//! wrote there, if one did, is named with it.

use super::error::ProfileError;
use super::overrides::Override;
use super::reader::{Problem, Reader};
use super::suggest;
use super::Profile;
use serde_path_to_error::Segment;
use std::fmt::Write;
use toml::{Table, Value};

/// One step of the path to a value: a key, or an index into an array.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// `drive.sigma_n_pa`, `measure.sphere_center_d[1]`.
fn dotted(at: &[Step]) -> String {
    let mut s = String::new();
    for step in at {
        match step {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => write!(s, ".{k}").expect("writing to a String"),
            Step::Index(i) => write!(s, "[{i}]").expect("writing to a String"),
        }
    }
    s
}

/// `key` under the table at `parent` (top level if empty).
fn within(parent: &str, key: &str) -> String {
    match parent {
        "" => key.to_string(),
        _ => format!("{parent}.{key}"),
    }
}

fn read(root: &Value) -> Result<Profile, (Vec<Step>, Problem)> {
    serde_path_to_error::deserialize(Reader(root)).map_err(|e| {
        let at = e.path().iter().map(|segment| match segment {
            Segment::Seq { index } => Step::Index(*index),
            Segment::Map { key } | Segment::Enum { variant: key } => Step::Key(key.clone()),
            Segment::Unknown => Step::Key("?".to_string()),
        });
        (at.collect(), e.into_inner())
    })
}

/// The last override that wrote at `at` or inside it, or below it (creating tables).
fn blame<'o>(at: &[Step], overrides: &'o [Override]) -> Option<&'o Override> {
    overrides.iter().rev().find(|o| {
        let n = at.len().min(o.key.len());
        n > 0
            && at[..n]
                .iter()
                .zip(&o.key)
                .all(|(step, key)| matches!(step, Step::Key(k) if k == key))
    })
}

/// Read `table` into a profile; `overrides` are the ones applied to it, to name in errors.
pub(super) fn profile(table: Table, overrides: &[Override]) -> Result<Profile, ProfileError> {
    let root = Value::Table(table);
    let (mut at, problem) = match read(&root) {
        Ok(profile) => return Ok(profile),
        Err(e) => e,
    };
    let key = dotted(&at);
    let culprit = blame(&at, overrides);
    let set_by = culprit.map(|o| o.spec.clone());
    let names = |names: &[&str], under: &str| -> Vec<String> {
        names.iter().map(|name| within(under, name)).collect()
    };
    Err(match problem {
        Problem::MissingField(field) => {
            at.push(Step::Key(field.to_string()));
            ProfileError::MissingKey {
                key: dotted(&first_missing(root, at)),
            }
        }
        Problem::UnknownField { field, allowed } => {
            let parent = dotted(&at[..at.len().saturating_sub(1)]);
            ProfileError::UnknownKey {
                // An override below an unknown key is reported by the key it was given.
                key: match culprit {
                    Some(o) if o.key.len() > at.len() => o.key.join("."),
                    _ => key,
                },
                suggestion: suggest::nearest(&field, allowed).map(|name| within(&parent, name)),
                allowed: names(allowed, &parent),
                set_by,
            }
        }
        Problem::NotATable { found, fields } => ProfileError::NotATable {
            allowed: names(fields, &key),
            key,
            found,
            set_by,
        },
        Problem::UnknownVariant { value, allowed } => ProfileError::UnknownValue {
            key,
            value,
            allowed: names(allowed, ""),
            set_by,
        },
        Problem::WrongValue { found, expected } => ProfileError::WrongValue {
            key,
            found,
            expected,
            set_by,
        },
        Problem::Other(message) => ProfileError::Unreadable {
            key,
            message,
            set_by,
        },
    })
}

/// serde names a missing section, not the first key it lacks: give the missing table an
/// empty one and read again, as long as what is then missing lies inside it.
fn first_missing(mut root: Value, mut at: Vec<Step>) -> Vec<Step> {
    loop {
        let Some((Step::Key(last), parent)) = at.split_last() else {
            return at;
        };
        let Some(slot) = table_at(&mut root, parent) else {
            return at;
        };
        slot.insert(last.clone(), Value::Table(Table::new()));
        match read(&root) {
            Err((inner, Problem::MissingField(field))) if inner == at => {
                at.push(Step::Key(field.to_string()));
            }
            _ => return at,
        }
    }
}

fn table_at<'v>(root: &'v mut Value, at: &[Step]) -> Option<&'v mut Table> {
    at.iter()
        .try_fold(root.as_table_mut()?, |table, step| match step {
            Step::Key(k) => table.get_mut(k)?.as_table_mut(),
            Step::Index(_) => None,
        })
}
