//! Run-wide choices of a simulation.

use crate::engine::contact::hertz_mindlin::LawParts;

/// Run-wide choices, fixed for a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimConfig {
    /// Time step (s).
    pub dt: f64,
    /// Verlet skin (m).
    pub skin: f64,
    /// Integrate rotations (spin, torque).
    pub rotation: bool,
    /// Evaluate velocity-dependent forces with the predicted end-of-step velocity
    /// (see [`crate::engine::integrator`]); off (the default, measured better): the
    /// half-step velocity, as LAMMPS.
    pub predict_velocity: bool,
    /// Which parts of the contact law are on.
    pub parts: LawParts,
    /// Gravity (m/s²), if any.
    pub gravity: Option<[f64; 3]>,
    /// Keep the energy ledger (work in, dissipation, the contacts' elastic energy):
    /// off, the force pass does not book the contacts' energy terms and the step not the
    /// external power, and the energy check (`check_every`) must be 0.
    pub ledger: bool,
    /// Reorder particles by Morton code at every neighbour rebuild.
    pub morton_reorder: bool,
    /// Largest overlap allowed, as a fraction of the smaller radius in contact.
    pub max_overlap_ratio: f64,
    /// Allowed energy growth beyond what is injected, relative to the energy scale of the
    /// run, before the run is declared unstable.
    pub max_energy_gain: f64,
    /// Steps between energy-growth checks (0: never).
    pub check_every: u64,
    /// Passes over fewer items than this run serially (results are identical either way).
    pub parallel_min: usize,
    /// The one switch between the SIMD kernels and the scalar reference: every pass over
    /// pairs or particles (neighbour build and rebuild test, filter, force pass) runs
    /// with lane type `SimdReal` when set, `f64` when not. The results are bitwise equal.
    pub simd: bool,
    /// The arithmetic of the pair law: all f64, or the law in f32 lanes (see
    /// [`Precision`]).
    pub precision: Precision,
    /// PFC's local (non-viscous) damping coefficient α: each free particle's force and
    /// torque component is reduced by α |F| sign(v) (Cundall 1987; PFC3D's ball `damp`,
    /// 0.7 by default there), v its velocity at the half step the force is evaluated at.
    /// 0 (the default): off, and the pass over the particles is skipped.
    pub local_damping: f64,
}

/// What the contact law (paper Eq. 1–3) is evaluated in. Positions, the branch vector,
/// the overlap, the contact arms, the relative velocity, the torques and every sum over
/// pairs or particles are f64 in both; `Mixed` rounds the law's inputs (normal, overlap,
/// effective radius and mass, relative velocity, coefficients, the stored shear force)
/// to f32, evaluates the law in f32 lanes (8 to a 256-bit register, twice the f64
/// lanes), and widens its forces, history and energy terms back to f64. The stored shear
/// force is then an f32 value carried from step to step. Results are bitwise the same
/// on every thread count and between the SIMD and scalar paths in both.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Precision {
    /// Everything in f64 (the default).
    #[default]
    F64,
    /// The law in f32 lanes, everything else f64.
    Mixed,
}

impl Precision {
    /// Every precision.
    pub const ALL: [Precision; 2] = [Precision::F64, Precision::Mixed];

    /// The precision named `s` (`f64` or `mixed`, as a profile's `time.precision`).
    pub fn parse(s: &str) -> crate::error::Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| crate::error::Error::invalid("precision", s, "f64 or mixed"))
    }

    /// The profile's name: `f64` or `mixed`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::Mixed => "mixed",
        }
    }
}

impl SimConfig {
    /// Defaults with time step `dt` (s) and neighbour skin `skin` (m).
    pub fn new(dt: f64, skin: f64) -> Self {
        Self {
            dt,
            skin,
            rotation: true,
            predict_velocity: false,
            parts: LawParts {
                friction: true,
                damping: true,
            },
            gravity: None,
            ledger: true,
            morton_reorder: true,
            max_overlap_ratio: 0.1,
            max_energy_gain: 0.05,
            check_every: 1000,
            parallel_min: 4096,
            simd: true,
            precision: Precision::F64,
            local_damping: 0.0,
        }
    }
}
