//! The profile's sections as serde structs, with the seed paper's defaults.

use serde::{Deserialize, Serialize};

/// Contact damping (paper Eq. 3c): calibrated to give exactly the restitution, or the
/// paper's formula with the tangent or the secant normal stiffness.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingMode {
    #[default]
    /// Damping set from the restitution.
    Restitution,
    /// The seed paper's formula with the tangent stiffness.
    SeedFormulaTangent,
    /// The seed paper's formula with the secant stiffness.
    SeedFormulaSecant,
}

/// Diameters between `dmin_ratio·d` and `dmax_ratio·d`, uniform by number or by mass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SizeDistribution {
    #[default]
    /// Diameters uniform by number.
    Number,
    /// Diameters uniform by mass.
    Mass,
}

/// Platform particles on a square lattice of spacing ≈ d, or that lattice jittered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlatformLayer {
    #[default]
    /// A square lattice.
    Square,
    /// A square lattice jittered in the plane.
    Random,
}

/// The platform particles' diameters: the flow's distribution (the paper's "particles",
/// bagnold's default) or all d.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlatformSizes {
    #[default]
    /// Drawn from the flow's size distribution.
    Flow,
    /// Every platform particle of diameter d.
    Mono,
}

/// Particle material; the defaults are paper Table 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus (Pa).
    pub young_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density (kg/m³).
    pub density_kg_m3: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Coefficient of restitution.
    pub restitution: f64,
    /// How damping follows from the restitution.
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
    /// Smallest diameter over d.
    pub dmin_ratio: f64,
    #[serde(default = "default_dmax_ratio")]
    /// Largest diameter over d.
    pub dmax_ratio: f64,
    #[serde(default)]
    /// Uniform by number or by mass.
    pub distribution: SizeDistribution,
    /// Any u64. TOML integers stop at i64::MAX, so a larger seed is written as a string of
    /// digits (`seed = "18446744073709551615"`), and written out that way (the `seed`
    /// serde module below).
    #[serde(
        default = "default_seed",
        deserialize_with = "seed::read",
        serialize_with = "seed::write"
    )]
    pub seed: u64,
}

/// `particles.seed` across TOML's signed integers: an integer up to i64::MAX as itself, any
/// u64 as a string of decimal digits.
pub(super) mod seed {
    use serde::de::{self, Unexpected, Visitor};
    use serde::{Deserializer, Serializer};
    use std::fmt;

    struct Seed;

    impl Visitor<'_> for Seed {
        type Value = u64;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(
                f,
                "an integer seed in 0..={max}; beyond {top}, TOML's largest integer, write it \
                 as a string of digits: seed = \"{max}\" or --set particles.seed={max}",
                max = u64::MAX,
                top = i64::MAX
            )
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
            u64::try_from(v).map_err(|_| E::invalid_value(Unexpected::Signed(v), &self))
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
            Ok(v)
        }

        fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
            let digits = !v.is_empty() && v.bytes().all(|b| b.is_ascii_digit());
            digits
                .then(|| v.parse().ok())
                .flatten()
                .ok_or_else(|| E::invalid_value(Unexpected::Str(v), &self))
        }
    }

    pub(in super::super) fn read<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        d.deserialize_any(Seed)
    }

    /// An integer where TOML can hold it, so every seed it can reads back as before.
    pub(in super::super) fn write<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
        match i64::try_from(*seed) {
            Ok(small) => s.serialize_i64(small),
            Err(_) => s.serialize_str(&seed.to_string()),
        }
    }
}

pub(super) fn default_dmin_ratio() -> f64 {
    0.81
}
pub(super) fn default_dmax_ratio() -> f64 {
    1.13
}
pub(super) fn default_seed() -> u64 {
    1
}

/// Cell geometry in units of d.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellSpec {
    /// Periodic lengths; each at least 2 × (dmax_ratio + skin_d), the neighbour search's
    /// rule. A side carries round(length) platform particles on each platform.
    pub lx_d: f64,
    /// Box length in y, in d.
    pub ly_d: f64,
    /// Lower bound of the initial platform-to-platform height: the lid starts at the larger
    /// of this and the height the flow's packing needs (at the default 0.35 solid fraction
    /// usually the packing's), and the servo sets the height during the run. It must exceed
    /// 2 × dmax_ratio, the platforms' clearance, below which no cell could ever use it.
    pub height_d: f64,
    /// Total particle count, platforms included: more than the 2 · round(lx_d) · round(ly_d)
    /// platform particles, and no more than the machine's memory holds (see `checks`).
    pub particles: usize,
    /// The platforms' lattice.
    pub platform_layer: PlatformLayer,
    /// The platform particles' diameters (`"flow"`, the default, or `"mono"`).
    #[serde(skip_serializing_if = "is_default")]
    pub platform_sizes: PlatformSizes,
    /// Particles per side of each platform's lattice, `[nx, ny]`; unset: round(lx_d) ×
    /// round(ly_d). `cell.particles` counts them (2 nx ny of it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub platform_lattice: Option<[usize; 2]>,
    /// Damped flow–platform contacts (true, the default); false: those contacts elastic,
    /// flow–flow contacts damped as the material says.
    #[serde(skip_serializing_if = "is_true")]
    pub platform_damping: bool,
    /// Rough platforms: flow particles whose centres lie within this depth (d) of a
    /// platform's centre plane join it after `platform_freeze_strain`; unset: the lattice
    /// alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub platform_frozen_depth_d: Option<f64>,
    /// Strain from the fresh packing at which the rough platforms freeze (with
    /// `platform_frozen_depth_d` only); unset:
    /// [`crate::shear::profile::DEFAULT_FREEZE_STRAIN`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub platform_freeze_strain: Option<f64>,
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
            platform_sizes: PlatformSizes::Flow,
            platform_lattice: None,
            platform_damping: true,
            platform_frozen_depth_d: None,
            platform_freeze_strain: None,
            initial_solid_fraction: 0.35,
        }
    }
}

/// The strain from the fresh packing at which rough platforms freeze when
/// `cell.platform_freeze_strain` is unset: past the start-up compression (a few strain) and
/// the first shear transient, so the frozen layer is the flow's packing against a platform.
pub const DEFAULT_FREEZE_STRAIN: f64 = 20.0;

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

fn is_true(v: &bool) -> bool {
    *v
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
    /// The longest the lid's momentum may take to relax, in nominal strain: when set, the
    /// lid's drag is the larger of σn·A/V and M·V/(s·h0) (docs/engine.md, the plane-shear
    /// cell); unset, σn·A/V.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servo_relaxation_strain: Option<f64>,
    /// The longest the lid's momentum may take to relax, in nominal strain, reached by a
    /// lighter inertia in the servo law: when set, the law's mass is min(M, s·c·h0/V), the
    /// drag c unchanged (docs/engine.md, the plane-shear cell); unset, the platform's mass M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servo_inertia_strain: Option<f64>,
}

pub(super) fn default_servo_max_speed_ratio() -> f64 {
    0.2
}

/// Time stepping and neighbour-list settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeSpec {
    /// Time steps per Hertz contact duration at the impact speed
    /// ([`crate::scene::shear_cell::DEFAULT_STEPS_PER_CONTACT`] by default).
    pub steps_per_contact: f64,
    /// Impact speed that sets the contact duration. 0 derives it from the drive: the shear
    /// velocity V, the largest relative speed the drive imposes.
    pub impact_speed_m_per_s: f64,
    /// Verlet skin in units of d.
    pub skin_d: f64,
    /// Largest overlap tolerated, as a fraction of the smaller radius in contact, before
    /// the run is called unstable.
    pub max_overlap_ratio: f64,
    /// The contact law's arithmetic: `f64` (the default), or `mixed` (the law in f32
    /// lanes; positions, geometry and sums f64).
    pub precision: crate::engine::sim::Precision,
}

impl Default for TimeSpec {
    fn default() -> Self {
        Self {
            steps_per_contact: crate::scene::shear_cell::DEFAULT_STEPS_PER_CONTACT,
            impact_speed_m_per_s: 0.0,
            skin_d: 0.15,
            max_overlap_ratio: 0.1,
            precision: crate::engine::sim::Precision::F64,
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
    /// Strain between samples.
    pub sample_every_strain: f64,
    /// Shear strain before which samples are discarded as transient.
    pub min_strain: f64,
    /// Batches for the batch-means standard error.
    pub batches: usize,
    /// Stop once stderr/mean of the shear rate and of the void ratio are below these.
    pub tol_shear_rate_rel: f64,
    /// Relative standard error of e to stop at.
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
    /// Write the time series CSV.
    pub timeseries: bool,
    /// Show progress while running (false: as `--quiet`).
    pub progress: bool,
    /// A VTK snapshot (`snapshots/step-NNNNNNNNN.vtp`, listed in `snapshots.pvd`) every
    /// this much nominal strain; off when unset. With `snapshots_every_steps` too, a
    /// snapshot whenever either comes due.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapshots_every_strain: Option<f64>,
    /// A snapshot every this many steps; off when unset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapshots_every_steps: Option<u64>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            timeseries: true,
            progress: true,
            snapshots_every_strain: None,
            snapshots_every_steps: None,
        }
    }
}

/// Which ingredients of the model the run switches on (`[model]`): each off costs
/// nothing (see `engine::sim::ingredients`). The defaults are the seed paper's cell, the
/// behaviour of a profile without the section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelSpec {
    /// Spins and torques (the surface speed ω × a in the contact's relative velocity).
    pub rotation: bool,
    /// Coulomb friction with the tangential spring (paper Eq. 1b–1c, 3b). Unset: on when
    /// `material.friction` > 0; `true` needs `material.friction` > 0; `false` runs
    /// frictionless spheres whatever the material's coefficient.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<bool>,
    /// Viscous damping (paper Eq. 3). Unset: on when `material.restitution` < 1; `true`
    /// needs `material.restitution` < 1; `false` runs elastic contacts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping: Option<bool>,
    /// Gravity: the plane-shear cell runs without it (paper §2, after Da Cruz et al.
    /// 2005), so only `false` is allowed.
    pub gravity: bool,
    /// What bounds the flow: `"particles"`, the paper's bumpy platforms of particles
    /// (rigid walls are the impact scene's, `bagnold collide --wall`).
    pub platforms: String,
    /// Measure the kinetic stress in the sphere (σ = contact + kinetic); off, the
    /// sphere's σn and τ are the contact stress alone and `kinetic_stress_fraction` is
    /// not given.
    pub kinetic_stress: bool,
    /// Keep the energy ledger; off, the summary's `energy_*` values are not given.
    pub ledger: bool,
    /// PFC3D's local (non-viscous) damping coefficient α in [0, 1): each free particle's
    /// force and torque component loses α |F| sign(v) (PFC's default 0.7; the paper's text
    /// names only the contacts' viscous damping). 0, the default: off.
    #[serde(skip_serializing_if = "is_zero")]
    pub local_damping: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for ModelSpec {
    fn default() -> Self {
        Self {
            rotation: true,
            friction: None,
            damping: None,
            gravity: false,
            platforms: "particles".into(),
            kinetic_stress: true,
            ledger: true,
            local_damping: 0.0,
        }
    }
}

/// When a run writes its checkpoint (`checkpoint.bagnold` in its output folder,
/// [`crate::shear::checkpoint`]): every `every_steps` steps, every `every_minutes` of wall
/// time, whichever comes first; 0 switches that trigger off, and both 0 switch periodic
/// checkpoints off (SIGINT and SIGTERM still write one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CheckpointSpec {
    pub every_steps: u64,
    pub every_minutes: f64,
}

impl Default for CheckpointSpec {
    /// Every 10 minutes: a lost run costs at most that, and a checkpoint of the 100 000
    /// particle cell (tens of MB) every 10 minutes costs nothing measurable.
    fn default() -> Self {
        Self {
            every_steps: 0,
            every_minutes: 10.0,
        }
    }
}
