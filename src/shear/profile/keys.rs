//! The hand-kept key schema: which keys each section allows and which are required.

use super::error::{parse_error, ProfileError};
use toml::{Table, Value};

/// The keys each section allows; deny_unknown_fields would reject the same keys, but
/// without the dotted path. `schema_matches_the_structs` keeps the two in step.
#[rustfmt::skip]
pub(super) const SECTIONS: [(&str, &[&str]); 7] = [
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
pub(super) const SCALARS: [&str; 2] = ["name", "description"];

/// Keys with no default, and what to tell a user who left one out.
#[rustfmt::skip]
pub(super) const REQUIRED: [(&str, &str, &str); 3] = [
    ("particles", "d_m", "the nominal particle diameter in m, e.g. 0.04"),
    ("drive", "sigma_n_pa", "the target vertical stress in Pa, e.g. 950"),
    ("drive", "shear_velocity_m_per_s", "the bottom platform speed V in m/s, e.g. 4"),
];

pub(super) fn section_keys(name: &str) -> Option<&'static [&'static str]> {
    SECTIONS.iter().find(|(s, _)| *s == name).map(|(_, k)| *k)
}

/// toml gives the key it was reading only in its Display ("…\nin `drive.sigma_n_pa`");
/// put it first so the message reads like the others.
pub(super) fn deserialize_error(e: toml::de::Error) -> ProfileError {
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
pub(super) fn unknown_key(key: &str, origin: &str) -> ProfileError {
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

pub(super) fn not_a_table(name: &str, found: &Value) -> ProfileError {
    parse_error(format!(
        "`{name}` must be a table ([{name}]), found {}",
        found.type_str()
    ))
}

/// Reject keys the structs would not take, naming the full dotted key.
pub(super) fn check_known_keys(table: &Table) -> Result<(), ProfileError> {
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
