//! Which parts of the pair model a force pass runs, as a type: [`PairParts`], a set of
//! compile-time switches that the pair law, the kernels and the scatter read as
//! constants, so a part that is off is not in the compiled loop at all (no flag is
//! tested per pair).
//!
//! The step picks one set per force pass from the simulation's run-time choices with
//! [`with_pair_parts!`](crate::with_pair_parts) (one `if` per switch, outside every
//! loop), and the monomorphised pass runs with it. Four switches give 16 sets; each is
//! instantiated for the SIMD lanes and the scalar reference, and
//! `tests/simd_parity.rs` holds every one of them to the scalar path. Contact records
//! are not a part of the pass: the step computes them after it, from the same geometry
//! ([`super::force::geometry`]), only on the steps that ask for them, so the law is not
//! compiled twice over for them.

pub use crate::engine::contact::hertz_mindlin::LawSet;

/// The parts of the model a pair pass computes, fixed at compile time: the law's own
/// ([`LawSet`]: friction with its history, damping) and these.
pub trait PairParts: LawSet + Copy + Send + Sync + 'static {
    /// Spin: the surface speed ω × a in the relative velocity, and torques (with
    /// friction).
    const ROTATION: bool;
    /// Book the energy terms (elastic energy, damping powers, slip and Mindlin energy)
    /// for the energy ledger.
    const LEDGER: bool;
    /// Keep the dashpot forces in the contact history: the ledger books the dashpots'
    /// work as the trapezoid of the last and the current force (see
    /// [`ShearState::damping`](crate::engine::contact::hertz_mindlin::ShearState::damping)).
    const DAMPING_HISTORY: bool = Self::LEDGER && Self::DAMPING;
    /// Keep a contact history at all: the shear spring's (friction) or the dashpots'.
    const HISTORY: bool = Self::FRICTION || Self::DAMPING_HISTORY;
}

/// The set with each switch given: `Parts<FRICTION, DAMPING, ROTATION, LEDGER>`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Parts<
    const FRICTION: bool,
    const DAMPING: bool,
    const ROTATION: bool,
    const LEDGER: bool,
>;

impl<const F: bool, const D: bool, const R: bool, const E: bool> LawSet for Parts<F, D, R, E> {
    const FRICTION: bool = F;
    const DAMPING: bool = D;
}

impl<const F: bool, const D: bool, const R: bool, const E: bool> PairParts for Parts<F, D, R, E> {
    const ROTATION: bool = R;
    const LEDGER: bool = E;
}

/// The run-time form of a [`PairParts`] set: what a step asks for, before
/// [`with_pair_parts!`](crate::with_pair_parts) turns it into a type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PairSwitches {
    pub friction: bool,
    pub damping: bool,
    pub rotation: bool,
    pub ledger: bool,
}

impl PairSwitches {
    /// The switches of the type `P`.
    pub fn of<P: PairParts>() -> Self {
        Self {
            friction: P::FRICTION,
            damping: P::DAMPING,
            rotation: P::ROTATION,
            ledger: P::LEDGER,
        }
    }

    /// All 16 sets, for the tests that hold each to the scalar reference.
    pub fn all() -> impl Iterator<Item = Self> {
        (0u8..16).map(|b| Self {
            friction: b & 1 != 0,
            damping: b & 2 != 0,
            rotation: b & 4 != 0,
            ledger: b & 8 != 0,
        })
    }
}

/// Run `$body` with `$P` the [`PairParts`] type of the run-time [`PairSwitches`] `$s`:
/// the one place a pass's parts become a type. One `if` per switch, so call it outside
/// the loops (once per pass).
#[macro_export]
#[doc(hidden)]
macro_rules! with_pair_parts {
    ($s:expr, $P:ident => $body:expr) => {{
        let s: $crate::engine::kernel::parts::PairSwitches = $s;
        $crate::with_pair_parts!(@pick [] [s.friction, s.damping, s.rotation, s.ledger] $P => $body)
    }};
    (@pick [$($done:tt)*] [] $P:ident => $body:expr) => {{
        type $P = $crate::engine::kernel::parts::Parts<$($done)*>;
        $body
    }};
    (@pick [$($done:tt)*] [$b:expr $(, $rest:expr)*] $P:ident => $body:expr) => {
        if $b {
            $crate::with_pair_parts!(@pick [$($done)* true,] [$($rest),*] $P => $body)
        } else {
            $crate::with_pair_parts!(@pick [$($done)* false,] [$($rest),*] $P => $body)
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The macro maps each run-time set onto the type with the same switches.
    #[test]
    fn every_switch_set_picks_its_own_type() {
        for s in PairSwitches::all() {
            let got = crate::with_pair_parts!(s, P => PairSwitches::of::<P>());
            assert_eq!(got, s);
        }
    }
}
