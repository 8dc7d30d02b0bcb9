//! Run profiles for the plane-shear cell: a TOML file plus `key.path=value` overrides,
//! resolved into a [`Profile`] and validated.
//!
//! Every mistake is reported by its dotted key (`drive.sigma_n_pa`): unknown keys with the
//! keys allowed there, wrong types with the key toml was reading, out-of-range values with
//! the value and the allowed range. Defaults are the seed paper's: Table 1 for the
//! material, the 9d × 9d × 10d, 912-particle cell of its §2, and the 0.81–1.13 size range
//! of the polystyrene beads (its Figure 2).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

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

fn parse_error(message: impl Into<String>) -> ProfileError {
    ProfileError::Parse {
        message: message.into(),
    }
}

/// Contact damping (paper Eq. 3c): calibrated to give exactly the restitution, or the
/// paper's formula with the tangent or the secant normal stiffness.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingMode {
    #[default]
    Restitution,
    SeedFormulaTangent,
    SeedFormulaSecant,
}

/// Diameters between `dmin_ratio·d` and `dmax_ratio·d`, uniform by number or by mass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SizeDistribution {
    #[default]
    Number,
    Mass,
}

/// Platform particles on a square lattice of spacing ≈ d, or that lattice jittered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlatformLayer {
    #[default]
    Square,
    Random,
}

/// Particle material; the defaults are paper Table 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialSpec {
    pub young_pa: f64,
    pub poisson: f64,
    pub density_kg_m3: f64,
    pub friction: f64,
    pub restitution: f64,
    pub damping: DampingMode,
}

impl Default for MaterialSpec {
    /// The paper's Table 1, from the one place that states it.
    fn default() -> Self {
        let m = crate::engine::contact::material::Material::seed_polystyrene();
        Self {
            young_pa: m.young_pa,
            poisson: m.poisson,
            density_kg_m3: m.density_kg_m3,
            friction: m.friction,
            restitution: m.restitution,
            damping: DampingMode::Restitution,
        }
    }
}

/// Particle sizes; `d_m` is required, the rest default to the paper's beads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Nominal diameter d (m); every `_d` length is in units of it.
    pub d_m: f64,
    #[serde(default = "default_dmin_ratio")]
    pub dmin_ratio: f64,
    #[serde(default = "default_dmax_ratio")]
    pub dmax_ratio: f64,
    #[serde(default)]
    pub distribution: SizeDistribution,
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_dmin_ratio() -> f64 {
    0.81
}
fn default_dmax_ratio() -> f64 {
    1.13
}
fn default_seed() -> u64 {
    1
}

/// Cell geometry in units of d.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellSpec {
    pub lx_d: f64,
    pub ly_d: f64,
    /// Initial platform-to-platform height; the servo sets it during the run.
    pub height_d: f64,
    /// Total particle count, platforms included.
    pub particles: usize,
    pub platform_layer: PlatformLayer,
    /// Solid fraction of the random sequential packing the flow starts from.
    pub initial_solid_fraction: f64,
}

impl Default for CellSpec {
    fn default() -> Self {
        Self {
            lx_d: 9.0,
            ly_d: 9.0,
            height_d: 10.0,
            particles: 912,
            platform_layer: PlatformLayer::Square,
            initial_solid_fraction: 0.35,
        }
    }
}

/// The drive; the target stress and the shear speed are required.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    /// Target vertical normal stress σn on the lid (Pa).
    pub sigma_n_pa: f64,
    /// Speed V of the bottom platform, which moves in −x (m/s).
    pub shear_velocity_m_per_s: f64,
    /// Largest lid speed as a fraction of V.
    #[serde(default = "default_servo_max_speed_ratio")]
    pub servo_max_speed_ratio: f64,
}

fn default_servo_max_speed_ratio() -> f64 {
    0.2
}

/// Time stepping and neighbour-list settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeSpec {
    /// Time steps per Hertz contact duration at the impact speed.
    pub steps_per_contact: f64,
    /// Impact speed that sets the contact duration. 0 derives it from the drive: the shear
    /// velocity V, the largest relative speed the drive imposes.
    pub impact_speed_m_per_s: f64,
    /// Verlet skin in units of d.
    pub skin_d: f64,
    /// Largest overlap tolerated, as a fraction of the smaller radius in contact, before
    /// the run is called unstable.
    pub max_overlap_ratio: f64,
}

impl Default for TimeSpec {
    fn default() -> Self {
        Self {
            steps_per_contact: 50.0,
            impact_speed_m_per_s: 0.0,
            skin_d: 0.15,
            max_overlap_ratio: 0.1,
        }
    }
}

impl TimeSpec {
    /// The impact speed the profile fixes, or `None` when the drive sets it.
    pub fn explicit_impact_speed_m_per_s(&self) -> Option<f64> {
        (self.impact_speed_m_per_s > 0.0).then_some(self.impact_speed_m_per_s)
    }
}

/// The measurement sphere and the steady-state stopping rule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeasureSpec {
    /// Centre in units of d, from the cell's corner in x, y and the bottom platform in z;
    /// `None`: the cell centre.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sphere_center_d: Option<[f64; 3]>,
    /// Radius in units of d; `None`: the largest clear of both platforms.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sphere_radius_d: Option<f64>,
    pub sample_every_strain: f64,
    /// Shear strain before which samples are discarded as transient.
    pub min_strain: f64,
    /// Batches for the batch-means standard error.
    pub batches: usize,
    /// Stop once stderr/mean of the shear rate and of the void ratio are below these.
    pub tol_shear_rate_rel: f64,
    pub tol_void_ratio_rel: f64,
    /// Stop here, converged or not.
    pub max_strain: f64,
}

impl Default for MeasureSpec {
    /// The run rules' defaults, from the one place that states them.
    fn default() -> Self {
        let r = crate::shear::run::RunSettings::default();
        Self {
            sphere_center_d: r.sphere.center_d,
            sphere_radius_d: r.sphere.radius_d,
            sample_every_strain: r.sample_every_strain,
            min_strain: r.min_strain,
            batches: r.batches,
            tol_shear_rate_rel: r.tol_shear_rate_rel,
            tol_void_ratio_rel: r.tol_void_ratio_rel,
            max_strain: r.max_strain,
        }
    }
}

/// What is written besides the summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSpec {
    pub timeseries: bool,
    pub progress: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            timeseries: true,
            progress: true,
        }
    }
}

/// One plane-shear run, fully resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(default)]
    pub material: MaterialSpec,
    pub particles: ParticleSpec,
    #[serde(default)]
    pub cell: CellSpec,
    pub drive: DriveSpec,
    #[serde(default)]
    pub time: TimeSpec,
    #[serde(default)]
    pub measure: MeasureSpec,
    #[serde(default)]
    pub output: OutputSpec,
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
            drive: DriveSpec {
                sigma_n_pa,
                shear_velocity_m_per_s,
                servo_max_speed_ratio: default_servo_max_speed_ratio(),
            },
            time: TimeSpec::default(),
            measure: MeasureSpec::default(),
            output: OutputSpec::default(),
        }
    }

    /// The profile as TOML, to store beside the results; [`parse`] reads it back equal.
    ///
    /// # Panics
    /// If `particles.seed` exceeds `i64::MAX`, which TOML cannot hold; [`Profile::validate`]
    /// rejects such a seed, so profiles from [`parse`] and [`load`] never panic here.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a validated profile is representable in TOML")
    }
}

/// The keys each section allows; deny_unknown_fields would reject the same keys, but
/// without the dotted path. `schema_matches_the_structs` keeps the two in step.
#[rustfmt::skip]
const SECTIONS: [(&str, &[&str]); 7] = [
    ("material", &["young_pa", "poisson", "density_kg_m3", "friction", "restitution", "damping"]),
    ("particles", &["d_m", "dmin_ratio", "dmax_ratio", "distribution", "seed"]),
    ("cell", &["lx_d", "ly_d", "height_d", "particles", "platform_layer",
        "initial_solid_fraction"]),
    ("drive", &["sigma_n_pa", "shear_velocity_m_per_s", "servo_max_speed_ratio"]),
    ("time", &["steps_per_contact", "impact_speed_m_per_s", "skin_d", "max_overlap_ratio"]),
    ("measure", &["sphere_center_d", "sphere_radius_d", "sample_every_strain", "min_strain",
        "batches", "tol_shear_rate_rel", "tol_void_ratio_rel", "max_strain"]),
    ("output", &["timeseries", "progress"]),
];
/// Top-level keys that are not sections.
const SCALARS: [&str; 2] = ["name", "description"];

/// Keys with no default, and what to tell a user who left one out.
#[rustfmt::skip]
const REQUIRED: [(&str, &str, &str); 3] = [
    ("particles", "d_m", "the nominal particle diameter in m, e.g. 0.04"),
    ("drive", "sigma_n_pa", "the target vertical stress in Pa, e.g. 950"),
    ("drive", "shear_velocity_m_per_s", "the bottom platform speed V in m/s, e.g. 4"),
];

fn section_keys(name: &str) -> Option<&'static [&'static str]> {
    SECTIONS.iter().find(|(s, _)| *s == name).map(|(_, k)| *k)
}

/// Parse a profile, apply `key.path=value` overrides in order, and validate the result.
///
/// An override's value is read as a TOML value (`25000`, `2.5e4`, `[4.5, 4.5, 5]`, `"x"`,
/// `true`); anything else is taken as a bare string, so `material.damping=seed-formula-secant`
/// works unquoted. Integers are accepted for float keys.
pub fn parse(text: &str, overrides: &[String]) -> Result<Profile, ProfileError> {
    let mut table: Table =
        toml::from_str(text).map_err(|e| parse_error(e.to_string().trim_end()))?;
    check_known_keys(&table)?;
    for spec in overrides {
        apply_override(&mut table, spec)?;
    }
    for (section, key, what) in REQUIRED {
        let present = table.get(section).and_then(Value::as_table);
        if !present.is_some_and(|t| t.contains_key(key)) {
            return Err(parse_error(format!(
                "missing required key `{section}.{key}` ({what}): set it under [{section}] \
                 or override it with {section}.{key}=<value>"
            )));
        }
    }
    let profile = Profile::deserialize(table).map_err(deserialize_error)?;
    profile.validate()?;
    Ok(profile)
}

/// [`parse`] the file at `path`.
pub fn load(path: &Path, overrides: &[String]) -> Result<Profile, ProfileError> {
    let text = std::fs::read_to_string(path).map_err(|e| ProfileError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse(&text, overrides)
}

/// toml gives the key it was reading only in its Display ("…\nin `drive.sigma_n_pa`");
/// put it first so the message reads like the others.
fn deserialize_error(e: toml::de::Error) -> ProfileError {
    let shown = e.to_string();
    let key = shown
        .strip_prefix(e.message())
        .and_then(|rest| rest.trim().strip_prefix("in `"))
        .and_then(|rest| rest.strip_suffix('`'));
    match key {
        Some(key) => parse_error(format!("{key}: {}", e.message())),
        None => parse_error(shown.trim_end()),
    }
}

/// `key` (dotted) is not in the schema; list what is allowed where it was written.
fn unknown_key(key: &str, origin: &str) -> ProfileError {
    let head = key.split('.').next().unwrap_or(key);
    let allowed: Vec<String> = match section_keys(head) {
        Some(keys) => keys.iter().map(|k| format!("{head}.{k}")).collect(),
        None => SCALARS
            .iter()
            .map(|s| s.to_string())
            .chain(SECTIONS.iter().map(|(s, _)| format!("[{s}]")))
            .collect(),
    };
    parse_error(format!(
        "unknown key `{key}`{origin}; allowed: {}",
        allowed.join(", ")
    ))
}

fn not_a_table(name: &str, found: &Value) -> ProfileError {
    parse_error(format!(
        "`{name}` must be a table ([{name}]), found {}",
        found.type_str()
    ))
}

/// Reject keys the structs would not take, naming the full dotted key.
fn check_known_keys(table: &Table) -> Result<(), ProfileError> {
    for (name, value) in table {
        let Some(keys) = section_keys(name) else {
            if SCALARS.contains(&name.as_str()) {
                continue;
            }
            return Err(unknown_key(name, ""));
        };
        let section = value.as_table().ok_or_else(|| not_a_table(name, value))?;
        if let Some(key) = section.keys().find(|k| !keys.contains(&k.as_str())) {
            return Err(unknown_key(&format!("{name}.{key}"), ""));
        }
    }
    Ok(())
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

fn apply_override(table: &mut Table, spec: &str) -> Result<(), ProfileError> {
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

/// Floats as a user would write them: `-5`, `0.04`, `3250000000`, `1e-12`.
fn show(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn check(ok: bool, key: &str, value: impl fmt::Display, allowed: &str) -> Result<(), ProfileError> {
    match ok {
        true => Ok(()),
        false => Err(ProfileError::Invalid {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }),
    }
}

/// The range a float key allows; NaN fails every one.
#[derive(Clone, Copy)]
enum Bound {
    Above(f64),
    AtLeast(f64),
    /// (lo, hi]
    OpenClosed(f64, f64),
    /// (lo, hi)
    Open(f64, f64),
}

/// Check `v` against `bound`; `noun` and `unit` (may be empty) word the allowed range.
#[rustfmt::skip]
fn range(key: &str, v: f64, bound: Bound, noun: &str, unit: &str) -> Result<(), ProfileError> {
    let (ok, allowed) = match bound {
        Bound::Above(lo) => (v.is_finite() && v > lo, format!("a finite {noun} > {}", show(lo))),
        Bound::AtLeast(lo) => (v.is_finite() && v >= lo, format!("a finite {noun} >= {}", show(lo))),
        Bound::OpenClosed(lo, hi) => (v > lo && v <= hi, format!("a {noun} in ({}, {}]", show(lo), show(hi))),
        Bound::Open(lo, hi) => (v > lo && v < hi, format!("a {noun} in ({}, {})", show(lo), show(hi))),
    };
    let allowed = if unit.is_empty() { allowed } else { format!("{allowed} {unit}") };
    check(ok, key, show(v), &allowed)
}

impl Profile {
    /// Check every range, then the cross-field constraints; the first violation is returned.
    pub fn validate(&self) -> Result<(), ProfileError> {
        use Bound::*;
        let (m, p, c) = (&self.material, &self.particles, &self.cell);
        let (d, t, s) = (&self.drive, &self.time, &self.measure);
        #[rustfmt::skip]
        let rows = [
            ("material.young_pa", m.young_pa, Above(0.0), "modulus", "Pa"),
            ("material.poisson", m.poisson, Open(-1.0, 0.5), "ratio", ""),
            ("material.density_kg_m3", m.density_kg_m3, Above(0.0), "density", "kg/m3"),
            ("material.friction", m.friction, AtLeast(0.0), "coefficient", ""),
            ("material.restitution", m.restitution, OpenClosed(0.0, 1.0), "coefficient", ""),
            ("particles.d_m", p.d_m, Above(0.0), "diameter", "m"),
            ("particles.dmin_ratio", p.dmin_ratio, Above(0.0), "ratio", ""),
            ("particles.dmax_ratio", p.dmax_ratio, Above(0.0), "ratio", ""),
            ("cell.lx_d", c.lx_d, Above(0.0), "length", "(in d)"),
            ("cell.ly_d", c.ly_d, Above(0.0), "length", "(in d)"),
            ("cell.height_d", c.height_d, Above(0.0), "height", "(in d)"),
            ("cell.initial_solid_fraction", c.initial_solid_fraction, OpenClosed(0.0, 0.38),
                "solid fraction", "(random sequential packing)"),
            ("drive.sigma_n_pa", d.sigma_n_pa, Above(0.0), "stress", "Pa"),
            ("drive.shear_velocity_m_per_s", d.shear_velocity_m_per_s, Above(0.0), "speed", "m/s"),
            ("drive.servo_max_speed_ratio", d.servo_max_speed_ratio, OpenClosed(0.0, 1.0),
                "fraction", "of the shear velocity"),
            ("time.steps_per_contact", t.steps_per_contact, AtLeast(5.0), "step count", ""),
            ("time.impact_speed_m_per_s", t.impact_speed_m_per_s, AtLeast(0.0), "speed",
                "m/s (0: the shear velocity)"),
            ("time.skin_d", t.skin_d, OpenClosed(0.0, 1.0), "skin", "(in d)"),
            ("time.max_overlap_ratio", t.max_overlap_ratio, OpenClosed(0.0, 0.5), "fraction",
                "of the smaller radius"),
            ("measure.sample_every_strain", s.sample_every_strain, Above(0.0), "strain", ""),
            ("measure.min_strain", s.min_strain, AtLeast(0.0), "strain", ""),
            ("measure.tol_shear_rate_rel", s.tol_shear_rate_rel, Above(0.0), "relative error", ""),
            ("measure.tol_void_ratio_rel", s.tol_void_ratio_rel, Above(0.0), "relative error", ""),
            ("measure.max_strain", s.max_strain, Above(s.min_strain), "strain",
                "(measure.min_strain)"),
        ];
        for (key, v, bound, noun, unit) in rows {
            range(key, v, bound, noun, unit)?;
        }
        // Batch means need a sample in every batch of the measuring window.
        let window = (s.max_strain - s.min_strain) / s.batches as f64;
        let r_max = (c.lx_d.min(c.ly_d) / 2.0).min(c.height_d / 2.0);
        let r = s.sphere_radius_d;
        let o = s.sphere_center_d;
        let inside = |o: [f64; 3]| {
            o.iter()
                .zip([c.lx_d, c.ly_d, c.height_d])
                .all(|(&x, l)| x >= 0.0 && x <= l)
        };
        // An off-centre sphere must still clear both platforms, z = 0 and z = height_d.
        let clear = match (o, r) {
            (Some([_, _, z]), Some(r)) => z - r >= 0.0 && z + r <= c.height_d,
            _ => true,
        };
        let o_shown = o.map_or(String::new(), |o| {
            format!("[{}, {}, {}]", show(o[0]), show(o[1]), show(o[2]))
        });
        let r_shown = r.map_or(String::new(), show);
        #[rustfmt::skip]
        let rules = [
            // TOML integers are signed, so a larger seed could not be written back out.
            (i64::try_from(p.seed).is_ok(), "particles.seed", p.seed.to_string(),
                format!("an integer in 0..={}", i64::MAX)),
            (c.particles >= 50, "cell.particles", c.particles.to_string(),
                "a count >= 50, platforms included".to_string()),
            (s.batches >= 4, "measure.batches", s.batches.to_string(), "a count >= 4".to_string()),
            (p.dmin_ratio < p.dmax_ratio, "particles.dmin_ratio", show(p.dmin_ratio),
                format!("a ratio below particles.dmax_ratio ({})", show(p.dmax_ratio))),
            (s.sample_every_strain <= window, "measure.sample_every_strain",
                show(s.sample_every_strain),
                format!("a strain <= (max_strain - min_strain) / batches = {}", show(window))),
            (o.is_none_or(inside), "measure.sphere_center_d", o_shown,
                format!("a point in the cell (in d): x in [0, {}], y in [0, {}], z in [0, {}]",
                    show(c.lx_d), show(c.ly_d), show(c.height_d))),
            (r.is_none_or(|r| r.is_finite() && r > 0.0 && r <= r_max), "measure.sphere_radius_d",
                r_shown.clone(),
                format!("a radius > 0 and <= min(cell.lx_d, cell.ly_d, cell.height_d)/2 = {}",
                    show(r_max))),
            (clear, "measure.sphere_radius_d", r_shown,
                format!("a radius keeping the sphere centred at z = {} clear of both platforms \
                    (z = 0 and z = cell.height_d)", o.map_or(String::new(), |o| show(o[2])))),
        ];
        for (ok, key, value, allowed) in rules {
            check(ok, key, value, &allowed)?;
        }
        Ok(())
    }
}

impl Profile {
    /// The shear cell this profile describes.
    pub fn cell_spec(&self) -> crate::scene::shear_cell::ShearCellSpec {
        use crate::engine::contact::material::{Damping, DampingStiffness, Material};
        let m = &self.material;
        let damping = match m.damping {
            DampingMode::Restitution => Damping::Restitution,
            DampingMode::SeedFormulaTangent => Damping::SeedFormula {
                stiffness: DampingStiffness::Tangent,
            },
            DampingMode::SeedFormulaSecant => Damping::SeedFormula {
                stiffness: DampingStiffness::Secant,
            },
        };
        crate::scene::shear_cell::ShearCellSpec {
            material: Material {
                young_pa: m.young_pa,
                poisson: m.poisson,
                density_kg_m3: m.density_kg_m3,
                friction: m.friction,
                restitution: m.restitution,
                damping,
                rigid: false,
            },
            d_m: self.particles.d_m,
            dmin_ratio: self.particles.dmin_ratio,
            dmax_ratio: self.particles.dmax_ratio,
            by_mass: self.particles.distribution == SizeDistribution::Mass,
            seed: self.particles.seed,
            lx_d: self.cell.lx_d,
            ly_d: self.cell.ly_d,
            height_d: self.cell.height_d,
            particles: self.cell.particles,
            random_platform: self.cell.platform_layer == PlatformLayer::Random,
            initial_solid_fraction: self.cell.initial_solid_fraction,
            sigma_n_pa: self.drive.sigma_n_pa,
            shear_velocity_m_per_s: self.drive.shear_velocity_m_per_s,
            servo_max_speed_ratio: self.drive.servo_max_speed_ratio,
            steps_per_contact: self.time.steps_per_contact,
            impact_speed_m_per_s: self.time.explicit_impact_speed_m_per_s(),
            skin_d: self.time.skin_d,
            max_overlap_ratio: self.time.max_overlap_ratio,
        }
    }

    /// The sampling and stopping rules this profile asks for.
    pub fn run_settings(&self) -> crate::shear::run::RunSettings {
        let m = &self.measure;
        crate::shear::run::RunSettings {
            sample_every_strain: m.sample_every_strain,
            min_strain: m.min_strain,
            batches: m.batches,
            tol_shear_rate_rel: m.tol_shear_rate_rel,
            tol_void_ratio_rel: m.tol_void_ratio_rel,
            max_strain: m.max_strain,
            sphere: crate::measure::SpherePlacement {
                center_d: m.sphere_center_d,
                radius_d: m.sphere_radius_d,
            },
        }
    }
}

impl From<ProfileError> for crate::error::Error {
    fn from(e: ProfileError) -> Self {
        crate::error::Error::Config(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "[particles]\nd_m = 0.04\n\
                           [drive]\nsigma_n_pa = 950.0\nshear_velocity_m_per_s = 4.0\n";

    /// Every key at a value other than its default.
    const FULL: &str = r#"
name = "table2-a"
description = "4 cm beads at 950 Pa"
material = { young_pa = 3e9, poisson = 0.3, density_kg_m3 = 1000.0, friction = 0.5, restitution = 0.8, damping = "seed-formula-secant" }
particles = { d_m = 0.04, dmin_ratio = 0.8, dmax_ratio = 1.2, distribution = "mass", seed = 7 }
cell = { lx_d = 8.0, ly_d = 8.0, height_d = 9.0, particles = 641, platform_layer = "random", initial_solid_fraction = 0.25 }
drive = { sigma_n_pa = 25000.0, shear_velocity_m_per_s = 2.0, servo_max_speed_ratio = 0.2 }
time = { steps_per_contact = 40.0, impact_speed_m_per_s = 2.0, skin_d = 0.2, max_overlap_ratio = 0.05 }
measure = { sphere_center_d = [4.0, 4.0, 4.5], sphere_radius_d = 3.5, sample_every_strain = 0.05, min_strain = 2.0, batches = 8, tol_shear_rate_rel = 0.02, tol_void_ratio_rel = 0.01, max_strain = 30.0 }
output = { timeseries = false, progress = false }
"#;

    fn with(overrides: &[&str]) -> Result<Profile, ProfileError> {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        parse(MINIMAL, &o)
    }

    fn message(r: Result<Profile, ProfileError>) -> String {
        r.expect_err("an error").to_string()
    }

    #[test]
    fn defaults_are_the_paper_values() {
        let p = with(&[]).expect("minimal profile parses");
        assert_eq!(p, Profile::seed(0.04, 950.0, 4.0));
        let m = &p.material;
        assert_eq!(
            (m.young_pa, m.poisson, m.density_kg_m3),
            (3.25e9, 0.34, 1095.0)
        );
        assert_eq!((m.friction, m.restitution), (0.6, 0.75));
        assert_eq!(
            (p.particles.dmin_ratio, p.particles.dmax_ratio),
            (0.81, 1.13)
        );
        assert_eq!(
            (p.cell.lx_d, p.cell.height_d, p.cell.particles),
            (9.0, 10.0, 912)
        );
        assert_eq!(
            (p.drive.servo_max_speed_ratio, p.measure.batches),
            (0.2, 10)
        );
        assert_eq!(p.measure.sphere_center_d, None);
        assert_eq!(p.time.explicit_impact_speed_m_per_s(), None);
    }

    #[test]
    fn full_profile_round_trips_through_toml_and_json() {
        let p = parse(FULL, &[]).expect("full profile parses");
        assert_ne!(p.material, MaterialSpec::default());
        assert_eq!(p.material.damping, DampingMode::SeedFormulaSecant);
        assert_eq!(p.particles.distribution, SizeDistribution::Mass);
        assert_eq!(p.cell.platform_layer, PlatformLayer::Random);
        assert_eq!(p.time.explicit_impact_speed_m_per_s(), Some(2.0));
        assert_eq!(parse(&p.to_toml_string(), &[]).as_ref(), Ok(&p));
        let minimal = Profile::seed(0.04, 950.0, 4.0);
        assert_eq!(parse(&minimal.to_toml_string(), &[]), Ok(minimal));
        let json = serde_json::to_string(&p).expect("profile serialises to JSON");
        assert_eq!(serde_json::from_str::<Profile>(&json).ok(), Some(p));
    }

    #[test]
    fn schema_matches_the_structs() {
        let p = parse(FULL, &[]).expect("full profile parses");
        let table = Table::try_from(&p).expect("profile serialises");
        for (name, value) in &table {
            match value.as_table() {
                Some(t) => assert_eq!(t.keys().collect::<Vec<_>>(), {
                    let mut keys = section_keys(name).expect(name).to_vec();
                    keys.sort_unstable();
                    keys
                }),
                None => assert!(SCALARS.contains(&name.as_str()), "{name}"),
            }
        }
        assert_eq!(table.len(), SCALARS.len() + SECTIONS.len());
    }

    #[test]
    fn unknown_keys_are_named_with_the_allowed_ones() {
        let msg = message(parse(&format!("{MINIMAL}sigma = 1\n"), &[]));
        assert!(msg.contains("`drive.sigma`"), "{msg}");
        assert!(
            msg.contains("drive.sigma_n_pa, drive.shear_velocity_m_per_s"),
            "{msg}"
        );
        let msg = message(with(&["drive.sigmaa=3"]));
        assert!(
            msg.contains("`drive.sigmaa` in override `drive.sigmaa=3`"),
            "{msg}"
        );
        assert!(msg.contains("drive.servo_max_speed_ratio"), "{msg}");
        let msg = message(parse(&format!("{MINIMAL}[drivee]\nx = 1\n"), &[]));
        assert!(
            msg.contains("`drivee`") && msg.contains("[measure]"),
            "{msg}"
        );
        for bad in ["drivee.x=1", "drive.sigma_n_pa.x=1", "nam=x", "drive=1"] {
            let key = bad.split('=').next().unwrap_or_default();
            assert!(message(with(&[bad])).contains(&format!("`{key}`")), "{bad}");
        }
        assert!(message(with(&["sigma_n_pa"])).contains("key.path=value"));
        let msg = message(parse(&format!("material = 3\n{MINIMAL}"), &[]));
        assert!(msg.contains("`material` must be a table"), "{msg}");
    }

    #[test]
    fn missing_required_keys_are_named() {
        let only_drive = "[drive]\nsigma_n_pa = 1.0\nshear_velocity_m_per_s = 1.0";
        assert!(message(parse(only_drive, &[])).contains("`particles.d_m`"));
        let no_drive = "[particles]\nd_m = 0.04";
        assert!(message(parse(no_drive, &[])).contains("`drive.sigma_n_pa`"));
        let msg = message(parse(&format!("{no_drive}\n[drive]\nsigma_n_pa = 1"), &[]));
        assert!(msg.contains("`drive.shear_velocity_m_per_s`"), "{msg}");
        let set = [
            "drive.sigma_n_pa=950".into(),
            "drive.shear_velocity_m_per_s=4".into(),
        ];
        assert_eq!(parse(no_drive, &set), Ok(Profile::seed(0.04, 950.0, 4.0)));
    }

    #[test]
    fn overrides_take_toml_values_and_bare_strings() {
        let p = with(&[
            "drive.sigma_n_pa=25000",
            "particles.d_m=0.01",
            "measure.sphere_center_d=[4.5,4.5,5]",
            "measure.sphere_radius_d = 3",
            "name=\"x\"",
            "description=plain words",
            "material.damping=seed-formula-tangent",
            "cell.particles=641",
            "output.progress=false",
            "time.skin_d=2e-1",
        ])
        .expect("overrides apply");
        assert_eq!((p.drive.sigma_n_pa, p.particles.d_m), (25000.0, 0.01));
        assert_eq!(p.measure.sphere_center_d, Some([4.5, 4.5, 5.0]));
        assert_eq!(p.measure.sphere_radius_d, Some(3.0));
        assert_eq!(p.name.as_deref(), Some("x"));
        assert_eq!(p.description.as_deref(), Some("plain words"));
        assert_eq!(p.material.damping, DampingMode::SeedFormulaTangent);
        assert_eq!(
            (p.cell.particles, p.output.progress, p.time.skin_d),
            (641, false, 0.2)
        );
        // Integer literals for floats in the file too; a later override wins.
        let ints = "[particles]\nd_m = 1\n[drive]\nsigma_n_pa = 950\nshear_velocity_m_per_s = 4";
        let p = parse(
            ints,
            &["drive.sigma_n_pa=1".into(), "drive.sigma_n_pa=2".into()],
        );
        let p = p.expect("integer floats parse");
        assert_eq!((p.particles.d_m, p.drive.sigma_n_pa), (1.0, 2.0));
    }

    #[test]
    fn wrong_types_name_the_key() {
        for bad in [
            "drive.sigma_n_pa=abc",
            "cell.particles=912.5",
            "material.damping=viscous",
            "measure.sphere_center_d=[1, 2]",
            "particles.seed=-1",
        ] {
            let key = bad.split('=').next().unwrap_or_default();
            let msg = message(with(&[bad]));
            assert!(
                msg.starts_with(&format!("profile error: {key}: ")),
                "{bad}: {msg}"
            );
        }
        assert!(message(parse("[drive\nsigma_n_pa = 1", &[])).contains("line 1"));
    }

    #[test]
    fn each_range_check_names_key_and_value() {
        // (override, key reported, value shown); cross-field checks report the partner key.
        #[rustfmt::skip]
        let cases = [
            ("material.young_pa=0", "material.young_pa", "0"),
            ("material.young_pa=inf", "material.young_pa", "inf"),
            ("material.poisson=0.5", "material.poisson", "0.5"),
            ("material.poisson=-1", "material.poisson", "-1"),
            ("material.density_kg_m3=-3", "material.density_kg_m3", "-3"),
            ("material.friction=-0.1", "material.friction", "-0.1"),
            ("material.restitution=0", "material.restitution", "0"),
            ("material.restitution=1.01", "material.restitution", "1.01"),
            ("particles.d_m=nan", "particles.d_m", "NaN"),
            ("particles.d_m=-1e-12", "particles.d_m", "-1e-12"),
            ("particles.dmin_ratio=0", "particles.dmin_ratio", "0"),
            ("particles.dmin_ratio=1.2", "particles.dmin_ratio", "1.2"),
            ("particles.dmax_ratio=-1", "particles.dmax_ratio", "-1"),
            ("particles.dmax_ratio=0.5", "particles.dmin_ratio", "0.81"),
            ("cell.lx_d=0", "cell.lx_d", "0"),
            ("cell.ly_d=-9", "cell.ly_d", "-9"),
            ("cell.height_d=0", "cell.height_d", "0"),
            ("cell.particles=49", "cell.particles", "49"),
            ("cell.initial_solid_fraction=0.39", "cell.initial_solid_fraction", "0.39"),
            ("cell.initial_solid_fraction=0", "cell.initial_solid_fraction", "0"),
            ("drive.sigma_n_pa=-5", "drive.sigma_n_pa", "-5"),
            ("drive.shear_velocity_m_per_s=0", "drive.shear_velocity_m_per_s", "0"),
            ("drive.servo_max_speed_ratio=1.5", "drive.servo_max_speed_ratio", "1.5"),
            ("drive.servo_max_speed_ratio=0", "drive.servo_max_speed_ratio", "0"),
            ("time.steps_per_contact=4.9", "time.steps_per_contact", "4.9"),
            ("time.impact_speed_m_per_s=-1", "time.impact_speed_m_per_s", "-1"),
            ("time.skin_d=0", "time.skin_d", "0"),
            ("time.max_overlap_ratio=0.6", "time.max_overlap_ratio", "0.6"),
            ("measure.sphere_center_d=[4.5, 4.5, 11]", "measure.sphere_center_d", "[4.5, 4.5, 11]"),
            ("measure.sphere_center_d=[-1, 4.5, 5]", "measure.sphere_center_d", "[-1, 4.5, 5]"),
            ("measure.sphere_radius_d=0", "measure.sphere_radius_d", "0"),
            ("measure.sphere_radius_d=4.6", "measure.sphere_radius_d", "4.6"),
            ("measure.sample_every_strain=0", "measure.sample_every_strain", "0"),
            ("measure.sample_every_strain=4", "measure.sample_every_strain", "4"),
            ("measure.min_strain=-1", "measure.min_strain", "-1"),
            ("measure.min_strain=40", "measure.max_strain", "40"),
            ("measure.batches=3", "measure.batches", "3"),
            ("measure.tol_shear_rate_rel=0", "measure.tol_shear_rate_rel", "0"),
            ("measure.tol_void_ratio_rel=-0.1", "measure.tol_void_ratio_rel", "-0.1"),
            ("measure.max_strain=2", "measure.max_strain", "2"),
        ];
        for (set, key, value) in cases {
            let err = with(&[set]).expect_err(set);
            assert!(
                matches!(&err, ProfileError::Invalid { key: k, .. } if k == key),
                "{set}: {err}"
            );
            let msg = err.to_string();
            assert!(
                msg.starts_with(&format!("invalid {key} = {value}: allowed ")),
                "{set}: {msg}"
            );
        }
        let msg = message(with(&["drive.sigma_n_pa=-5"]));
        assert_eq!(
            msg,
            "invalid drive.sigma_n_pa = -5: allowed a finite stress > 0 Pa"
        );
        // Off-centre, the sphere must still clear the bottom platform.
        let msg = message(with(&[
            "measure.sphere_center_d=[4.5,4.5,2]",
            "measure.sphere_radius_d=3",
        ]));
        assert!(
            msg.starts_with("invalid measure.sphere_radius_d = 3: allowed"),
            "{msg}"
        );
        assert!(with(&["measure.sphere_radius_d=4.5"]).is_ok());
        // Only a seed TOML cannot hold is refused; parse can never produce one.
        let mut p = Profile::seed(0.04, 950.0, 4.0);
        p.particles.seed = u64::MAX;
        let msg = p.validate().expect_err("seed beyond i64").to_string();
        assert!(
            msg.starts_with("invalid particles.seed = 18446744073709551615"),
            "{msg}"
        );
    }

    #[test]
    fn load_reads_files_and_names_missing_ones() {
        let dir = std::env::temp_dir().join(format!("bagnold-profile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("run.toml");
        std::fs::write(&path, FULL).expect("write profile");
        let p = load(&path, &["drive.sigma_n_pa=950".into()]).expect("profile loads");
        assert_eq!(p.drive.sigma_n_pa, 950.0);
        let err = load(&dir.join("absent.toml"), &[]).expect_err("no such file");
        assert!(matches!(err, ProfileError::Io { .. }));
        assert!(err.to_string().contains("absent.toml"), "{err}");
        std::fs::remove_dir_all(&dir).expect("clean temp dir");
        assert_eq!(
            (show(3.25e9), show(1e-12), show(0.04)),
            ("3250000000".into(), "1e-12".into(), "0.04".into())
        );
    }
}
