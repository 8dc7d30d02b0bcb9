//! Sweeps: a profile's `[sweep]` table lists values for some of its dotted keys, and the
//! sweep's points are every combination of them, each a whole profile.
//!
//! ```toml
//! [sweep]
//! "drive.sigma_n_pa" = [950.0, 25000.0]
//! "drive.shear_velocity_m_per_s" = [3.0, 30.0, 118.0]
//! ```
//!
//! The keys are the ones `--set` takes (quoted as one key, or written as nested tables:
//! `[sweep.drive]` with `sigma_n_pa = [...]` is the same key). The points are the cartesian
//! product in one stable order: the keys sorted by their dotted names, the last varying
//! fastest, each key's values in the order written. Point `K` (from 0) is therefore
//! always the same combination, whoever counts: a Slurm array task, a GNU parallel job or
//! the machine running all of them. Each point's profile is the file without `[sweep]`,
//! with the point's values applied as `--set` overrides (so the same parser, the same
//! error messages by dotted key, the same validator), and every point is resolved and
//! validated before anything runs: a bad value is refused naming the point, its values,
//! the key and the allowed range.
//!
//! One job per file: this one the sweep's definition and its points,
//! [`folder`](crate::shear::sweep::folder) a sweep's output folder (its plan, a folder per
//! point, running points), [`collect`](crate::shear::sweep::collect) merging the finished
//! points into one table.

pub mod collect;
pub mod folder;

use std::collections::BTreeMap;
use std::path::Path;

use toml::{Table, Value};

use crate::shear::profile::{self, Profile, ProfileError};

/// The table of a profile that declares a sweep.
pub const SWEEP_TABLE: &str = "sweep";

/// The most points a sweep may have: each is a whole run, and a product past this is a
/// mistake in the lists, not a plan.
pub const MAX_POINTS: usize = 100_000;

/// Why a sweep cannot be run as written.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The file cannot be read or is not TOML.
    #[error(transparent)]
    Profile(Box<ProfileError>),
    /// The profile has no `[sweep]` table.
    #[error("sweep error: the profile declares no [sweep] table (e.g. [sweep] \"drive.sigma_n_pa\" = [950.0, 25000.0]); `bagnold run` runs a profile without one")]
    NoSweep,
    /// `sweep` is not a table.
    #[error("sweep error: `sweep` must be a table ([sweep]) of dotted profile keys with lists of values, found {found}")]
    NotATable { found: String },
    /// A key's entry is not a list of values.
    #[error("sweep error: sweep.\"{key}\" must be a list of values, e.g. [950.0, 25000.0], found {found}")]
    NotAList { key: String, found: String },
    /// A key with an empty list: the product would have no point.
    #[error("sweep error: sweep.\"{key}\" lists no value; allowed: a list of at least one value")]
    Empty { key: String },
    /// A list entry that is a table: an override sets one value, never a section.
    #[error("sweep error: sweep.\"{key}\"[{index}] is a table; allowed: values a key takes (numbers, strings, booleans, lists)")]
    TableValue { key: String, index: usize },
    /// The same dotted key written twice (quoted and as nested tables).
    #[error("sweep error: sweep.\"{key}\" is written twice (as a quoted dotted key and as nested tables)")]
    Duplicate { key: String },
    /// The `[sweep]` table lists no key.
    #[error(
        "sweep error: [sweep] lists no key; allowed: dotted profile keys with lists of values"
    )]
    NoKeys,
    /// More points than [`MAX_POINTS`].
    #[error("sweep error: the lists make {count} points; allowed: at most {max}")]
    TooMany { count: String, max: usize },
    /// A point whose profile is refused.
    #[error("sweep point {point} of {count} ({label}): {source}")]
    Point {
        point: usize,
        count: usize,
        label: String,
        source: Box<ProfileError>,
    },
}

impl From<SweepError> for crate::error::Error {
    fn from(e: SweepError) -> Self {
        crate::error::Error::caused("sweep", e)
    }
}

/// One point of a sweep: its values and its resolved, validated profile.
#[derive(Clone, Debug)]
pub struct Point {
    /// The point's number, from 0, in the sweep's order.
    pub index: usize,
    /// `key=value` for each swept key, in key order: the `--set` overrides that make the
    /// point's profile from the base.
    pub overrides: Vec<String>,
    /// The point's values as JSON, by key (for the plan, `point.json` and `collect`).
    pub values: serde_json::Map<String, serde_json::Value>,
    /// The base profile with the point's overrides.
    pub profile: Profile,
}

impl Point {
    /// `drive.sigma_n_pa=950.0 drive.shear_velocity_m_per_s=3.0`.
    pub fn label(&self) -> String {
        self.overrides.join(" ")
    }
}

/// A sweep: its keys, the base profile as TOML, and every point.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The swept dotted keys, sorted.
    pub keys: Vec<String>,
    /// The profile without `[sweep]`, as TOML in a canonical form (keys sorted, comments
    /// gone), so two files that differ only in layout make the same sweep.
    pub base: String,
    /// Every point, `points[k].index == k`.
    pub points: Vec<Point>,
}

/// Read the sweep the profile at `path` declares and resolve every point; a TOML syntax
/// error names the file.
pub fn load(path: &Path) -> Result<Sweep, SweepError> {
    let text = profile::read(path).map_err(|e| SweepError::Profile(Box::new(e)))?;
    parse(&text).map_err(|e| match e {
        SweepError::Profile(inner) => SweepError::Profile(Box::new(inner.in_file(path))),
        other => other,
    })
}

/// The sweep a profile's text declares, every point resolved and validated.
pub fn parse(text: &str) -> Result<Sweep, SweepError> {
    let mut table: Table = toml::from_str(text).map_err(|e| {
        SweepError::Profile(Box::new(ProfileError::Syntax {
            path: None,
            message: e.to_string().trim_end().to_string(),
        }))
    })?;
    let lists = match table.remove(SWEEP_TABLE) {
        None => return Err(SweepError::NoSweep),
        Some(Value::Table(t)) => {
            let mut lists = BTreeMap::new();
            flatten("", t, &mut lists)?;
            lists
        }
        Some(other) => {
            return Err(SweepError::NotATable {
                found: kind(&other).to_string(),
            })
        }
    };
    if lists.is_empty() {
        return Err(SweepError::NoKeys);
    }
    let count = lists
        .values()
        .try_fold(1usize, |n, l| n.checked_mul(l.len()))
        .filter(|&n| n <= MAX_POINTS)
        .ok_or_else(|| SweepError::TooMany {
            count: lists
                .values()
                .map(|l| l.len().to_string())
                .collect::<Vec<_>>()
                .join(" × "),
            max: MAX_POINTS,
        })?;
    let base = toml::to_string(&table).expect("a table read from TOML writes back as TOML");
    let keys: Vec<String> = lists.keys().cloned().collect();
    let lists: Vec<Vec<Value>> = lists.into_values().collect();
    let points = (0..count)
        .map(|index| {
            let chosen = digits(index, &lists);
            let overrides: Vec<String> = keys
                .iter()
                .zip(&chosen)
                .map(|(k, v)| format!("{k}={}", toml_text(v)))
                .collect();
            let values = keys
                .iter()
                .zip(&chosen)
                .map(|(k, v)| (k.clone(), json(v)))
                .collect();
            let profile =
                profile::parse(&base, &overrides).map_err(|source| SweepError::Point {
                    point: index,
                    count,
                    label: overrides.join(" "),
                    source: Box::new(source),
                })?;
            Ok(Point {
                index,
                overrides,
                values,
                profile,
            })
        })
        .collect::<Result<Vec<_>, SweepError>>()?;
    Ok(Sweep { keys, base, points })
}

/// The values of point `index`: its digits in the mixed radix of the list lengths, the
/// last list varying fastest.
fn digits(mut index: usize, lists: &[Vec<Value>]) -> Vec<&Value> {
    let mut chosen: Vec<&Value> = lists
        .iter()
        .rev()
        .map(|l| {
            let v = &l[index % l.len()];
            index /= l.len();
            v
        })
        .collect();
    chosen.reverse();
    chosen
}

/// The lists under `t` by dotted key (`prefix` is the key of `t` itself).
fn flatten(
    prefix: &str,
    t: Table,
    out: &mut BTreeMap<String, Vec<Value>>,
) -> Result<(), SweepError> {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(inner) => flatten(&key, inner, out)?,
            Value::Array(list) => {
                if list.is_empty() {
                    return Err(SweepError::Empty { key });
                }
                if let Some(index) = list.iter().position(Value::is_table) {
                    return Err(SweepError::TableValue { key, index });
                }
                if out.contains_key(&key) {
                    return Err(SweepError::Duplicate { key });
                }
                out.insert(key, list);
            }
            other => {
                return Err(SweepError::NotAList {
                    found: format!("{} {other}", kind(&other)),
                    key,
                })
            }
        }
    }
    Ok(())
}

/// A value as TOML text for its override: toml's own form, except that a float far from 1
/// takes an exponent (`1e-9`, not `0.000000001`); both read back to the same f64.
fn toml_text(v: &Value) -> String {
    match v {
        Value::Float(f) if f.is_finite() && *f != 0.0 && !(1e-4..1e15).contains(&f.abs()) => {
            format!("{f:e}")
        }
        other => other.to_string(),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a datetime",
        Value::Array(_) => "a list",
        Value::Table(_) => "a table",
    }
}

/// A TOML value as JSON (a non-finite float, which JSON cannot hold, as null; a datetime,
/// which no profile key takes, as its text).
fn json(v: &Value) -> serde_json::Value {
    use serde_json::Value as J;
    match v {
        Value::String(s) => J::String(s.clone()),
        Value::Integer(i) => J::from(*i),
        Value::Float(f) => serde_json::Number::from_f64(*f).map_or(J::Null, J::Number),
        Value::Boolean(b) => J::Bool(*b),
        Value::Datetime(d) => J::String(d.to_string()),
        Value::Array(a) => J::Array(a.iter().map(json).collect()),
        Value::Table(t) => J::Object(t.iter().map(|(k, v)| (k.clone(), json(v))).collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "[particles]\nd_m = 0.04\n[drive]\nsigma_n_pa = 950.0\n\
                        shear_velocity_m_per_s = 2.6\n";

    #[test]
    fn points_are_the_product_in_sorted_key_order_last_fastest() {
        let text = format!(
            "{BASE}[sweep]\n\"drive.sigma_n_pa\" = [950.0, 25000.0]\n\
             drive.shear_velocity_m_per_s = [3, 30.0, 118.0]\n"
        );
        let s = parse(&text).unwrap();
        assert_eq!(
            s.keys,
            ["drive.shear_velocity_m_per_s", "drive.sigma_n_pa"].map(String::from)
        );
        assert_eq!(s.points.len(), 6);
        let got: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| {
                (
                    p.profile.drive.shear_velocity_m_per_s,
                    p.profile.drive.sigma_n_pa,
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                (3.0, 950.0),
                (3.0, 25000.0),
                (30.0, 950.0),
                (30.0, 25000.0),
                (118.0, 950.0),
                (118.0, 25000.0)
            ]
        );
        assert_eq!(
            s.points[3].label(),
            "drive.shear_velocity_m_per_s=30.0 drive.sigma_n_pa=25000.0"
        );
        assert!(s.points.iter().enumerate().all(|(k, p)| p.index == k));
        let tiny = parse(&format!(
            "{BASE}[sweep]\n\"time.max_overlap_ratio\" = [1e-9, 2.5e-5]\n"
        ))
        .unwrap();
        assert_eq!(tiny.points[0].overrides, ["time.max_overlap_ratio=1e-9"]);
        assert_eq!(tiny.points[1].profile.time.max_overlap_ratio, 2.5e-5);
        // The base profile has no [sweep] and reads back as the profile it was.
        assert!(!s.base.contains("sweep"));
        assert_eq!(
            profile::parse(&s.base, &[]).unwrap().drive.sigma_n_pa,
            950.0
        );
    }

    #[test]
    fn a_bad_point_is_refused_by_point_key_and_range() {
        let text = format!("{BASE}[sweep]\n\"drive.sigma_n_pa\" = [950.0, -5.0]\n");
        let e = parse(&text).unwrap_err().to_string();
        assert!(
            e.starts_with("sweep point 1 of 2 (drive.sigma_n_pa=-5.0): invalid drive.sigma_n_pa = -5: allowed"),
            "{e}"
        );
        let text = format!("{BASE}[sweep]\n\"drive.sigma_nn\" = [950.0]\n");
        let e = parse(&text).unwrap_err().to_string();
        assert!(
            e.contains("unknown key `drive.sigma_nn` in override `drive.sigma_nn=950.0`"),
            "{e}"
        );
    }

    #[test]
    fn malformed_sweep_tables_are_refused_by_key() {
        for (sweep, want) in [
            ("[sweep]\n", "lists no key"),
            (
                "[sweep]\n\"drive.sigma_n_pa\" = 950.0\n",
                "must be a list of values",
            ),
            ("[sweep]\n\"drive.sigma_n_pa\" = []\n", "lists no value"),
            (
                "[sweep]\n\"drive.sigma_n_pa\" = [{ a = 1 }]\n",
                "[0] is a table",
            ),
            (
                "[sweep]\n\"drive.sigma_n_pa\" = [1.0]\n[sweep.drive]\nsigma_n_pa = [2.0]\n",
                "written twice",
            ),
        ] {
            let e = parse(&format!("{BASE}{sweep}")).unwrap_err().to_string();
            assert!(e.contains(want), "{sweep:?}: {e}");
        }
        let e = parse(&format!("sweep = 3\n{BASE}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("`sweep` must be a table"), "{e}");
        assert!(matches!(parse(BASE), Err(SweepError::NoSweep)));
        let big = format!(
            "{BASE}[sweep]\n\"drive.sigma_n_pa\" = [{0}]\n\"particles.seed\" = [{0}]\n\
             \"drive.servo_max_speed_ratio\" = [{0}]\n",
            vec!["1"; 50].join(",")
        );
        let e = parse(&big).unwrap_err().to_string();
        assert!(
            e.contains("make 50 × 50 × 50 points; allowed: at most 100000"),
            "{e}"
        );
    }
}
