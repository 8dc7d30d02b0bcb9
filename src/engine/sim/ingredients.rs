//! The ingredients of a simulation's model, each switched on by the scene that needs it,
//! and how the step turns them into compiled code.
//!
//! | ingredient | set by | compiled as |
//! |---|---|---|
//! | rotation | `SimConfig::rotation` | `PairParts::ROTATION` (law, torques); one `if` per step in the integrator |
//! | friction | `SimConfig::parts.friction` | `PairParts::FRICTION` (law, history, torques) |
//! | damping | `SimConfig::parts.damping` | `PairParts::DAMPING` (law) |
//! | contact records | `Simulation::set_record_contacts` | `PairParts::RECORD` (stores, records) |
//! | energy ledger | `SimConfig::ledger` | `PairParts::LEDGER` (energy terms) and [`StepParts::LEDGER`] (external power, booking) |
//! | gravity | `SimConfig::gravity` | [`StepParts::GRAVITY`] |
//! | rigid walls | the `walls` of [`Simulation::new`] (none: particle platforms only) | [`StepParts::WALLS`] |
//! | kinetic stress | the measurement's setting (`shear::run::RunSettings::kinetic_stress`) | not in the step: computed at a sample or not |
//! | local damping | `SimConfig::local_damping` > 0 | one test per force pass; a pass over the particles when on |
//!
//! The pair-level switches ([`PairParts`]) are a type picked once per force pass
//! ([`with_pair_parts!`](crate::with_pair_parts)); the step-level ones ([`StepParts`])
//! a type picked once per step ([`with_step_parts!`](crate::with_step_parts)). A part
//! that is off is not in the compiled loop. The two sets are apart so their product
//! is not instantiated: 32 pair passes (each for the SIMD lanes and the scalar
//! reference) and 8 steps, not 256 steps.
//!
//! [`PairParts`]: crate::engine::kernel::parts::PairParts
//! [`Simulation::new`]: super::Simulation::new

use super::Simulation;

/// The parts of the step outside the pair loop, fixed at compile time.
pub trait StepParts: Copy + 'static {
    /// Gravity on the free particles (and its power in the ledger).
    const GRAVITY: bool;
    /// Rigid walls: their motion, their contacts and their power.
    const WALLS: bool;
    /// The energy ledger: external power before and after the forces, and the booking.
    const LEDGER: bool;
}

/// The step set with each switch given: `Step<GRAVITY, WALLS, LEDGER>`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Step<const GRAVITY: bool, const WALLS: bool, const LEDGER: bool>;

impl<const G: bool, const W: bool, const E: bool> StepParts for Step<G, W, E> {
    const GRAVITY: bool = G;
    const WALLS: bool = W;
    const LEDGER: bool = E;
}

/// Every step part compiled in, each then still skipped when its run-time state is off
/// (no gravity vector, no walls, the ledger off): what "compiled in but off" means in the
/// bench. A step of any simulation with it gives the bits of the step compiled for it.
pub type WidestStep = Step<true, true, true>;

/// Run `$body` with `$S` the [`StepParts`] type of the run-time switches
/// `(gravity, walls, ledger)`: one `if` per switch, once per step.
#[macro_export]
#[doc(hidden)]
macro_rules! with_step_parts {
    ($s:expr, $S:ident => $body:expr) => {{
        let (gravity, walls, ledger): (bool, bool, bool) = $s;
        $crate::with_step_parts!(@pick [] [gravity, walls, ledger] $S => $body)
    }};
    (@pick [$($done:tt)*] [] $S:ident => $body:expr) => {{
        type $S = $crate::engine::sim::ingredients::Step<$($done)*>;
        $body
    }};
    (@pick [$($done:tt)*] [$b:expr $(, $rest:expr)*] $S:ident => $body:expr) => {
        if $b {
            $crate::with_step_parts!(@pick [$($done)* true,] [$($rest),*] $S => $body)
        } else {
            $crate::with_step_parts!(@pick [$($done)* false,] [$($rest),*] $S => $body)
        }
    };
}

/// Which ingredients a simulation runs, as a report (`bagnold run` prints it and the
/// summary keeps it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Ingredients {
    /// Spins integrated; the surface speed in the contact law; torques.
    pub rotation: bool,
    /// Coulomb friction and the tangential spring.
    pub friction: bool,
    /// Viscous damping.
    pub damping: bool,
    /// Gravity on the free particles.
    pub gravity: bool,
    /// Rigid walls (false: particle platforms or none).
    pub walls: bool,
    /// The energy ledger.
    pub ledger: bool,
    /// PFC's local damping ([`crate::SimConfig::local_damping`] > 0).
    #[serde(default)]
    pub local_damping: bool,
}

impl Ingredients {
    /// The names of the ingredients that are on, in a fixed order.
    pub fn names_on(&self) -> Vec<&'static str> {
        [
            (self.rotation, "rotation"),
            (self.friction, "friction"),
            (self.damping, "damping"),
            (self.gravity, "gravity"),
            (self.walls, "walls"),
            (self.ledger, "ledger"),
            (self.local_damping, "local_damping"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect()
    }
}

impl Simulation {
    /// The ingredients this simulation runs (contact records are asked for per step, see
    /// [`Simulation::set_record_contacts`]).
    pub fn ingredients(&self) -> Ingredients {
        let c = &self.config;
        Ingredients {
            rotation: c.rotation,
            friction: c.parts.friction,
            damping: c.parts.damping,
            gravity: c.gravity.is_some(),
            walls: !self.walls.is_empty(),
            ledger: c.ledger,
            local_damping: c.local_damping > 0.0,
        }
    }
}
