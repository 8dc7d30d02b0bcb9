//! The pair loop of the step: filter, force and scatter passes (see
//! [`crate::engine::kernel`]), with the history and the energy sums booked beside the
//! scatter.

use super::ledger::{ContactRecord, Mark, StepStats};
use super::{Precision, SimConfig, Simulation};
use crate::engine::domain::Domain;
use crate::engine::history::PairHistory;
use crate::engine::kernel::force::geometry;
use crate::engine::kernel::parts::PairParts;
use crate::engine::kernel::scatter::scatter;
use crate::engine::kernel::{self, PairView};
use crate::engine::kernel::{lane3, PairForces};
use crate::engine::real::Real;
use crate::engine::store::{Hot, Vec3Cols};

impl Simulation {
    /// Pair forces of the current state, with lane type `L` and the model's parts `P`
    /// fixed (the step picks them, see `Simulation::compute_forces`).
    pub(super) fn pair_forces<L: Real, P: PairParts>(&mut self) {
        let Simulation {
            particles,
            nlist,
            hist,
            hist_prev,
            touching,
            filter_rec,
            motion_rec,
            spin_rec,
            hist_src,
            pair_out,
            table,
            domain,
            config,
            stats,
            contacts,
            record_contacts,
            times,
            stage_timing,
            ..
        } = self;
        let timing = *stage_timing;
        let ta = Mark::now(timing);
        let (h, c) = (&particles.hot, &particles.cold);
        let (vel, omega) = law_velocities(h, config);
        let pm = config.parallel_min;
        kernel::fill_records(&h.pos, &c.radius, pm, filter_rec);
        kernel::filter_records::<L>(nlist, filter_rec, domain, pm, touching);
        let tb = Mark::now(timing);
        // The force pass's motion records, only when a pair touches.
        if !touching.is_empty() {
            let spins = P::ROTATION.then_some(omega);
            kernel::fill_motion_records(vel, spins, &c.mass, pm, motion_rec, spin_rec);
        }
        let view = PairView {
            rec: filter_rec,
            motion: motion_rec,
            spin: spin_rec,
            material: &c.material,
            table,
            domain: *domain,
            dt: config.dt,
            parallel_min: config.parallel_min,
        };
        hist_src.clear();
        if P::HISTORY {
            hist.sources(touching, hist_src);
        }
        if P::DAMPING_HISTORY {
            // The ledger's dashpot forces (zero where none was kept yet).
            hist.states.keep_damping();
        }
        // The law's arithmetic, chosen once per pass (see `Precision`).
        match config.precision {
            Precision::F64 => kernel::forces::<L, P, false>(
                &view,
                nlist,
                &hist.states,
                hist_src,
                touching,
                pair_out,
            ),
            Precision::Mixed => kernel::forces::<L, P, true>(
                &view,
                nlist,
                &hist.states,
                hist_src,
                touching,
                pair_out,
            ),
        }
        let tc = Mark::now(timing);
        times.filter_s += tb.since(ta);
        times.force_s += tc.since(tb);
        let record = *record_contacts;
        let h = &mut particles.hot;
        let h_len = h.pos.len();
        let (force, torque, pos) = (&mut h.force, &mut h.torque, &h.pos);
        let (radius, domain) = (&particles.cold.radius, &*domain);
        let out = &*pair_out;
        let mut scatter_pass = || {
            // A constant: one of the two scatters is compiled into this pass.
            if scatters_torques::<P>() {
                scatter::<true>(out, force, torque, pm);
            } else {
                scatter::<false>(out, force, torque, pm);
            }
        };
        let mut bookkeeping = || {
            if P::HISTORY {
                // This step's histories replace last step's: pairs that stopped touching
                // lose theirs. The ones this pass read are kept aside (an edit between
                // steps recomputes this pass from them), their buffers reused.
                std::mem::swap(hist, hist_prev);
            }
            keep_pass::<P>(out, touching, hist, stats);
            if record {
                contact_records(out, pos, radius, domain, contacts);
            }
        };
        if h_len >= pm {
            // The scatter (parallel over particle ranges) beside the serial bookkeeping;
            // they share only the read-only force-pass output.
            rayon::join(scatter_pass, bookkeeping);
        } else {
            // Small scenes: no fork (a join costs microseconds, more from outside a pool).
            scatter_pass();
            bookkeeping();
        }
        times.scatter_s += tc.elapsed();
    }
}

/// What a force pass leaves for the next (the serial part of the scatter stage): with
/// history, its histories as `hist`'s columns and its touching pairs as `hist`'s pairs;
/// its counts and ledger terms added to `stats`.
pub(super) fn keep_pass<P: PairParts>(
    out: &PairForces,
    touching: &[u32],
    hist: &mut PairHistory,
    stats: &mut StepStats,
) {
    if P::HISTORY {
        out.collect_history::<P>(&mut hist.states);
        hist.pairs.clear();
        hist.pairs.extend_from_slice(touching);
    }
    stats.add_pairs::<P>(out);
}

/// Whether the scatter adds torques: only friction makes them, only rotation uses them.
pub(super) const fn scatters_torques<P: PairParts>() -> bool {
    P::FRICTION && P::ROTATION
}

/// The velocities and spins the law reads: the predicted ones with
/// `SimConfig::predict_velocity`, else the half-step ones.
pub(super) fn law_velocities<'a>(h: &'a Hot, config: &SimConfig) -> (&'a Vec3Cols, &'a Vec3Cols) {
    if config.predict_velocity {
        (&h.vel_pred, &h.omega_pred)
    } else {
        (&h.vel, &h.omega)
    }
}

/// The contact records of a force pass `out` (the measurement's), in pair order: the
/// force from the pass, the contact point and branch vector from the same geometry the
/// law used ([`geometry`] at `f64`, the same bits as its lanes). A pass of its own, run
/// only on the steps that record, so the law is compiled without it.
fn contact_records(
    out: &PairForces,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    records: &mut Vec<ContactRecord>,
) {
    records.reserve(out.len());
    for (c, &[i, j]) in out.ends.iter().enumerate() {
        let (a, b) = (i as usize, j as usize);
        let pos_i = pos.get(a);
        let g = geometry(dom, pos_i, pos.get(b), radius[a], radius[b]);
        let (o, l) = out.at(c);
        records.push(ContactRecord {
            i,
            j,
            force: lane3(&o.force, l),
            point: g.point(pos_i),
            branch: g.d,
        });
    }
}
