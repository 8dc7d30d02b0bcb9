//! Run profiles for the plane-shear cell: a TOML file plus `key.path=value` overrides,
//! resolved into a [`Profile`] and validated.
//!
//! Every mistake is reported by its dotted key (`drive.sigma_n_pa`): unknown keys with the
//! keys allowed there and the nearest of them if it is close ("did you mean"), missing
//! required keys, wrong types with what the key takes, and out-of-range values with the
//! value and the allowed range (see [`ProfileError`]); a TOML syntax error names the file.
//! The serde structs are the only schema: the table is read through `serde_path_to_error`,
//! which supplies the dotted path, and serde's own errors supply the allowed keys.
//! Defaults are the seed paper's: Table 1 for the material, the 9d × 9d × 10d,
//! 912-particle cell of its §2, and the 0.81–1.13 size range of the polystyrene beads
//! (its Figure 2).
//!
//! Overrides apply in order and a later one of the same key wins (see [`parse`]).
//!
//! One job per file: `schema` the sections and their defaults, `overrides` the `--set`
//! overrides, `reader` and `decode` the reading of the table with errors by key, `suggest`
//! the nearest allowed name to a misspelt one, `checks` the ranges, `convert` the
//! shear-cell spec and run settings, `error` [`ProfileError`].

mod checks;
mod convert;
mod decode;
mod error;
mod overrides;
mod reader;
mod schema;
mod suggest;
#[cfg(test)]
mod tests;

pub use error::ProfileError;
pub use schema::{
    CellSpec, CheckpointSpec, DampingMode, DriveSpec, MaterialSpec, MeasureSpec, ModelSpec,
    OutputSpec, ParticleSpec, PlatformLayer, PlatformSizes, SizeDistribution, TimeSpec,
    DEFAULT_FREEZE_STRAIN,
};

use overrides::apply_override;
use schema::{default_dmax_ratio, default_dmin_ratio, default_seed, default_servo_max_speed_ratio};
use serde::{Deserialize, Serialize};
use std::path::Path;
use toml::Table;

/// One plane-shear run, fully resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// A label (the default output folder).
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Free text.
    pub description: Option<String>,
    #[serde(default)]
    /// `[material]`.
    pub material: MaterialSpec,
    /// `[particles]`.
    pub particles: ParticleSpec,
    #[serde(default)]
    /// `[cell]`.
    pub cell: CellSpec,
    /// `[drive]`.
    pub drive: DriveSpec,
    #[serde(default)]
    /// `[time]`.
    pub time: TimeSpec,
    #[serde(default)]
    /// `[measure]`.
    pub measure: MeasureSpec,
    #[serde(default)]
    /// `[output]`.
    pub output: OutputSpec,
    #[serde(default)]
    pub checkpoint: CheckpointSpec,
    #[serde(default)]
    /// `[model]`: the ingredients the run switches on.
    pub model: ModelSpec,
}

impl Profile {
    /// The paper's cell and material with the three required values; every other key at
    /// its default.
    pub fn seed(d_m: f64, sigma_n_pa: f64, shear_velocity_m_per_s: f64) -> Self {
        Self {
            name: None,
            description: None,
            material: MaterialSpec::default(),
            particles: ParticleSpec {
                d_m,
                dmin_ratio: default_dmin_ratio(),
                dmax_ratio: default_dmax_ratio(),
                distribution: SizeDistribution::Number,
                seed: default_seed(),
            },
            cell: CellSpec::default(),
            model: ModelSpec::default(),
            drive: DriveSpec {
                sigma_n_pa,
                shear_velocity_m_per_s,
                servo_max_speed_ratio: default_servo_max_speed_ratio(),
                servo_relaxation_strain: None,
                servo_inertia_strain: None,
            },
            time: TimeSpec::default(),
            measure: MeasureSpec::default(),
            output: OutputSpec::default(),
            checkpoint: CheckpointSpec::default(),
        }
    }

    /// The profile as TOML, to store beside the results; [`parse`] reads it back equal. A
    /// seed beyond `i64::MAX`, which a TOML integer cannot hold, is written as a string of
    /// digits, which [`parse`] reads.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("every profile is representable in TOML")
    }
}

/// A profile's `name` as a folder name: the default output folder is `out/<this>`, so a
/// name is only a label and can never leave `out/`. Every character outside
/// `[A-Za-z0-9._-]` becomes `_`, leading dots are dropped (no `..`, no hidden folder), and
/// what is left empty becomes `run`.
pub fn folder_name(name: &str) -> String {
    let safe: String = name
        .chars()
        .map(|ch| match ch {
            'A'..='Z' | 'a'..='z' | '0'..='9' | '.' | '_' | '-' => ch,
            _ => '_',
        })
        .collect();
    let safe = safe.trim_start_matches('.');
    if safe.is_empty() {
        "run".to_string()
    } else {
        safe.to_string()
    }
}

/// Parse a profile, apply `key.path=value` overrides in order, and validate the result.
///
/// An override's value is read as a TOML value (`25000`, `2.5e4`, `[4.5, 4.5, 5]`, `"x"`,
/// `true`); anything else is taken as a bare string, so `material.damping=seed-formula-secant`
/// works unquoted. Integers are accepted for float keys. An override sets one value: of a
/// key the profile does not have, or of a whole section, it is refused like the file's own
/// mistakes, and the error names it.
///
/// Overrides apply in order, each over the file and over those before it, so of two that
/// set the same key the later wins: `--set drive.sigma_n_pa=1 --set drive.sigma_n_pa=2`
/// runs at 2 Pa. This is the rule, not an accident (a wrapper's `--set` defaults can be
/// overridden by the caller's), and an error at a key set twice names the later override.
pub fn parse(text: &str, overrides: &[String]) -> Result<Profile, ProfileError> {
    let mut table: Table = toml::from_str(text).map_err(|e| ProfileError::Syntax {
        path: None,
        message: e.to_string().trim_end().to_string(),
    })?;
    let applied = overrides
        .iter()
        .map(|spec| apply_override(&mut table, spec))
        .collect::<Result<Vec<_>, _>>()?;
    let profile = decode::profile(table, &applied)?;
    profile.validate()?;
    Ok(profile)
}

/// [`parse`] the file at `path`; a TOML syntax error names the file.
pub fn load(path: &Path, overrides: &[String]) -> Result<Profile, ProfileError> {
    parse(&read(path)?, overrides).map_err(|e| e.in_file(path))
}

/// The text of the profile file at `path`.
pub fn read(path: &Path) -> Result<String, ProfileError> {
    std::fs::read_to_string(path).map_err(|e| ProfileError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}
