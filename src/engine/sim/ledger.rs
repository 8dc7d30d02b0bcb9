//! What a simulation books as it runs: the energy ledger, the per-step sums of the force
//! pass, the stage timers, and the contact records the measurement reads.

use crate::engine::kernel::parts::PairParts;
use crate::engine::kernel::{lane, PairForces};

/// Energy bookkeeping since the start of the run (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyLedger {
    /// Work done on the free particles by kinematic particles, walls and gravity.
    pub work_in: f64,
    /// Energy dissipated by normal damping (J).
    pub damping_normal: f64,
    /// Energy dissipated by tangential damping (J).
    pub damping_tangential: f64,
    /// Energy dissipated by frictional slip (J).
    pub friction_slip: f64,
    /// Energy created in the shear springs by ks changing under a stored force (the
    /// incremental Mindlin law is not conservative; see `ContactOutput`).
    pub mindlin_stiffness: f64,
    /// Energy dissipated by local damping (J; [`crate::SimConfig::local_damping`]).
    pub local_damping: f64,
    /// System energy (free kinetic + elastic) at the start.
    pub initial_energy: f64,
}

impl EnergyLedger {
    /// All dissipated energy (J).
    pub fn dissipated(&self) -> f64 {
        self.damping_normal + self.damping_tangential + self.friction_slip + self.local_damping
    }

    /// Book one step of length `dt`: the trapezoidal work of the prescribed motions and
    /// gravity (`power_before`, `power_after`: the external power at both ends), and the
    /// step's dissipation and stiffness energy.
    pub fn book(&mut self, power_before: f64, power_after: f64, s: &StepStats, dt: f64) {
        self.work_in += 0.5 * (power_before + power_after) * dt;
        self.damping_normal += s.damping_power_n * dt;
        self.damping_tangential += s.damping_power_t * dt;
        self.friction_slip += s.slip_energy;
        self.mindlin_stiffness += s.stiffness_energy;
        // The damping force of the step's end times the half-step velocity it was evaluated
        // with: first order in dt (the dashpots' trapezoid would need last step's force).
        self.local_damping += s.local_damping_power * dt;
    }
}

/// One contact as the measurement sees it: force on `i` at `point`, branch vector
/// `branch` = x_i − x_j (minimum image). For a wall contact `j` is `u32::MAX - wall`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactRecord {
    /// Index of the first particle.
    pub i: u32,
    /// Index of the second particle (`u32::MAX - k` for wall k).
    pub j: u32,
    /// Force on `i` (N).
    pub force: [f64; 3],
    /// Contact point (m).
    pub point: [f64; 3],
    /// Branch vector x_i − x_j (minimum image) (m).
    pub branch: [f64; 3],
}

/// Per-step observations of the force pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepStats {
    /// Touching contacts.
    pub contacts: usize,
    /// Largest overlap over the smaller radius.
    pub max_overlap_ratio: f64,
    /// Elastic energy stored in the contacts (J).
    pub elastic_energy: f64,
    /// Power of normal damping (W).
    pub damping_power_n: f64,
    /// Power of tangential damping (W).
    pub damping_power_t: f64,
    /// Energy lost to slip this pass (J).
    pub slip_energy: f64,
    /// Energy the Mindlin stiffness change created this pass (J).
    pub stiffness_energy: f64,
    /// Power dissipated by local damping at the forces of this pass (W, ≥ 0).
    pub local_damping_power: f64,
}

impl StepStats {
    /// Count one contact with these observations.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn add(
        &mut self,
        overlap_ratio: f64,
        elastic_energy: f64,
        damping_power_n: f64,
        damping_power_t: f64,
        slip_energy: f64,
        stiffness_energy: f64,
    ) {
        self.contacts += 1;
        self.max_overlap_ratio = self.max_overlap_ratio.max(overlap_ratio);
        self.elastic_energy += elastic_energy;
        self.damping_power_n += damping_power_n;
        self.damping_power_t += damping_power_t;
        self.slip_energy += slip_energy;
        self.stiffness_energy += stiffness_energy;
    }

    /// Add the touching pairs of a force pass, serially in pair order (one order of the
    /// sums whatever the thread count): their count and largest overlap, and their energy
    /// terms when the parts `P` keep the ledger.
    pub fn add_pairs<P: PairParts>(&mut self, out: &PairForces) {
        for c in 0..out.len() {
            let (o, l) = out.at(c);
            if P::LEDGER {
                self.add(
                    lane(&o.overlap_ratio, l),
                    lane(&o.elastic_energy, l),
                    lane(&o.damping_power_n, l),
                    lane(&o.damping_power_t, l),
                    lane(&o.slip_energy, l),
                    lane(&o.stiffness_energy, l),
                );
            } else {
                self.contacts += 1;
                self.max_overlap_ratio = self.max_overlap_ratio.max(lane(&o.overlap_ratio, l));
            }
        }
    }
}

/// Wall time spent in each stage of the step since the start (s), from `Instant` timers
/// around each stage, kept only while [`super::Simulation::set_stage_timing`] is on (the
/// sixteen clock reads of a step were 3.8 % of `bagnold paper --quick`'s samples on a Zen 5).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageTimes {
    /// Kicks and drift.
    pub integrate_s: f64,
    /// Rebuild checks and rebuilds (Morton reorder, cell grid, history remap).
    pub neighbor_s: f64,
    /// Of `neighbor_s`, inside rebuilds: the wrap, the Morton order and the permutation
    /// of the particle columns and the old list.
    pub rebuild_reorder_s: f64,
    /// Of `neighbor_s`: the list build (cell grid, bins, the scan of candidates).
    pub rebuild_build_s: f64,
    /// Of `neighbor_s`: the contact history saved by particle pair and restored on the
    /// new list.
    pub rebuild_history_s: f64,
    /// Distance filter over candidate pairs.
    pub filter_s: f64,
    /// Contact law over touching pairs.
    pub force_s: f64,
    /// Scatter of forces and torques, energy sums, zeroing.
    pub scatter_s: f64,
    /// Walls, gravity, energy ledger, stability checks.
    pub other_s: f64,
}

/// A stage timer's mark: the time now if the stage timers are on, else nothing (and no
/// clock read).
#[derive(Clone, Copy)]
pub(crate) struct Mark(Option<std::time::Instant>);

impl Mark {
    #[inline(always)]
    pub(crate) fn now(on: bool) -> Self {
        Self(on.then(std::time::Instant::now))
    }

    /// Seconds from `earlier` to this mark (0 with the timers off).
    #[inline(always)]
    pub(crate) fn since(self, earlier: Mark) -> f64 {
        match (self.0, earlier.0) {
            (Some(a), Some(b)) => (a - b).as_secs_f64(),
            _ => 0.0,
        }
    }

    /// Seconds from this mark to now (0 with the timers off).
    #[inline(always)]
    pub(crate) fn elapsed(self) -> f64 {
        self.0.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }
}
