//! What defines a shear-cell run's physics: the material, the size distribution, the
//! cell, the drive and the resolution.

use crate::engine::contact::material::Material;
use crate::engine::sim::Precision;

/// The default time steps per Hertz contact time: the fastest resolution whose systematic
/// errors the full `bagnold tradeoff` plan found within 0.5 % of converged in both of its
/// states (`docs/tradeoff/tradeoff.md`: restitution +0.28 %, energy closure ≈ 2e-4, the
/// flow's γ̇d, e and τ/σn within their errors); 50 until 2026-12-22.
pub const DEFAULT_STEPS_PER_CONTACT: f64 = 35.0;

/// Everything that defines a shear cell run's physics (a profile maps onto this).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShearCellSpec {
    /// The particles' material.
    pub material: Material,
    /// Mean diameter d (m).
    pub d_m: f64,
    /// Smallest diameter over d.
    pub dmin_ratio: f64,
    /// Largest diameter over d.
    pub dmax_ratio: f64,
    /// Diameters uniform by mass (true) or by number (false).
    pub by_mass: bool,
    /// Random seed of the packing.
    pub seed: u64,
    /// Box length in x, in d.
    pub lx_d: f64,
    /// Box length in y, in d.
    pub ly_d: f64,
    /// Nominal platform-to-platform height (the start is looser; the servo closes it).
    pub height_d: f64,
    /// Total particles, platforms included.
    pub particles: usize,
    /// Jitter the platform lattice in the plane.
    pub random_platform: bool,
    /// Solid fraction of the initial packing.
    pub initial_solid_fraction: f64,
    /// Normal stress σn the servo holds (Pa).
    pub sigma_n_pa: f64,
    /// Shear velocity V of the bottom platform (m/s).
    pub shear_velocity_m_per_s: f64,
    /// The lid's speed limit over V.
    pub servo_max_speed_ratio: f64,
    /// The longest the lid's momentum may take to relax, in nominal strain s: the servo's
    /// drag is then at least M·V/(s·h0) (M the lid mass, h0 = `height_d`·d); `None` (the
    /// default): the drag is σn·A/V alone. See [`crate::scene::shear_cell::servo`].
    pub servo_relaxation_strain: Option<f64>,
    /// The longest the lid's momentum may take to relax under its drag c, in nominal
    /// strain s, reached by lightening the servo law's inertia instead of stiffening the
    /// drag: the law's mass is min(M, s·c·h0/V) (M the platform's mass). `None`: M. See
    /// [`crate::scene::shear_cell::servo`].
    pub servo_inertia_strain: Option<f64>,
    /// Time steps per Hertz contact time ([`DEFAULT_STEPS_PER_CONTACT`] by default).
    pub steps_per_contact: f64,
    /// Impact speed for the time step; `None`: the shear velocity V, the largest relative
    /// speed the drive imposes.
    pub impact_speed_m_per_s: Option<f64>,
    /// Neighbour skin, in d.
    pub skin_d: f64,
    /// The contact law's arithmetic (see [`Precision`]).
    pub precision: Precision,
    /// Largest overlap over the smaller radius before the run stops.
    pub max_overlap_ratio: f64,
    /// Which ingredients of the model the cell runs (a profile's `[model]`).
    pub model: CellModel,
    /// How the platforms are made (a profile's `cell.platform_*`); the default is the
    /// paper's cell as bagnold has always built it.
    pub platforms: PlatformOptions,
}

/// Variants of the platforms, for the loose-row hypotheses (`bagnold paper --only
/// loose-rows`). Each is decided when the cell is built (the lattice, the radii, one pair
/// coefficient), so none costs anything in the step; all off is the paper's cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlatformOptions {
    /// Every platform particle of diameter d (the flow's distribution is still drawn, so
    /// the flow's packing is the same); false: diameters from the flow's distribution.
    pub monodisperse: bool,
    /// Particles per side of each platform's square lattice, (nx, ny); `None`:
    /// (round(lx_d), round(ly_d)), a pitch of about d.
    pub lattice: Option<[usize; 2]>,
    /// Flow–platform contacts without damping (normal and tangential dashpots off for
    /// those pairs only); false: damped as flow–flow contacts.
    pub undamped: bool,
    /// Rough platforms of the flow's own particles; `None`: the lattice alone.
    pub frozen: Option<FrozenPlatforms>,
}

/// Rough platforms frozen from the flow (a profile's `cell.platform_frozen_depth_d` and
/// `cell.platform_freeze_strain`): the built cell runs `after_strain` strain units at its
/// σn and V, then every flow particle whose centre lies within `depth_d`·d of a
/// platform's centre plane joins that platform ([`super::ShearCell::refrozen`]): the
/// platform becomes its lattice plus the random layer the flow had packed against it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrozenPlatforms {
    /// The depth from each platform's centre plane within which flow particles freeze (d).
    pub depth_d: f64,
    /// Strain run before freezing, from the fresh packing.
    pub after_strain: f64,
}

/// The ingredients of the model a cell switches on (the rest of the engine's are off in
/// this scene: no gravity, no rigid walls; contacts are recorded on the steps the
/// measurement samples).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CellModel {
    /// Spins and torques.
    pub rotation: bool,
    /// Friction; `None`: on when the material's coefficient is > 0. `Some(true)` with a
    /// coefficient of 0 is refused.
    pub friction: Option<bool>,
    /// Damping; `None`: on when the material's restitution is < 1. `Some(true)` with a
    /// restitution of 1 is refused.
    pub damping: Option<bool>,
    /// The energy ledger.
    pub ledger: bool,
    /// PFC's local damping coefficient α (0: off; [`crate::SimConfig::local_damping`]).
    #[serde(default)]
    pub local_damping: f64,
}

impl Default for CellModel {
    /// The seed paper's cell: rotation and the ledger on, friction and damping as the
    /// material has them.
    fn default() -> Self {
        Self {
            rotation: true,
            friction: None,
            damping: None,
            ledger: true,
            local_damping: 0.0,
        }
    }
}

impl ShearCellSpec {
    /// The paper's 9d × 9d × 10d, 912-particle cell of Table 1 polystyrene.
    pub fn seed(d_m: f64, sigma_n_pa: f64, shear_velocity_m_per_s: f64) -> Self {
        Self {
            material: Material::seed_polystyrene(),
            d_m,
            dmin_ratio: 0.81,
            dmax_ratio: 1.13,
            by_mass: false,
            seed: 1,
            lx_d: 9.0,
            ly_d: 9.0,
            height_d: 10.0,
            particles: 912,
            random_platform: false,
            initial_solid_fraction: 0.35,
            sigma_n_pa,
            shear_velocity_m_per_s,
            servo_max_speed_ratio: 0.2,
            servo_relaxation_strain: None,
            servo_inertia_strain: None,
            steps_per_contact: DEFAULT_STEPS_PER_CONTACT,
            impact_speed_m_per_s: None,
            skin_d: 0.15,
            precision: Precision::F64,
            max_overlap_ratio: 0.1,
            model: CellModel::default(),
            platforms: PlatformOptions::default(),
        }
    }
}
