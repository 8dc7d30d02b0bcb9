//! The pair loop of the step: filter, force and scatter passes (see
//! [`crate::engine::kernel`]), with the history and the energy sums booked beside the
//! scatter.

use std::time::Instant;

use super::Simulation;
use crate::engine::kernel::scatter::scatter;
use crate::engine::kernel::{self, PairView};
use crate::engine::real::Real;

impl Simulation {
    /// Pair forces of the current state, with lane type `L` and the law's parts fixed.
    pub(super) fn pair_forces<L: Real, const FRICTION: bool, const DAMPING: bool>(&mut self) {
        let Simulation {
            particles,
            nlist,
            hist,
            hist_prev,
            touching,
            hist_src,
            pair_out,
            table,
            domain,
            config,
            stats,
            contacts,
            record_contacts,
            times,
            ..
        } = self;
        let ta = Instant::now();
        let (h, c) = (&particles.hot, &particles.cold);
        let (vel, omega) = if config.predict_velocity {
            (&h.vel_pred, &h.omega_pred)
        } else {
            (&h.vel, &h.omega)
        };
        let view = PairView {
            pos: &h.pos,
            vel,
            omega,
            radius: &c.radius,
            mass: &c.mass,
            material: &c.material,
            table,
            domain: *domain,
            dt: config.dt,
            rotation: config.rotation,
            parallel_min: config.parallel_min,
        };
        let pm = config.parallel_min;
        kernel::filter::<L>(nlist, &h.pos, &c.radius, domain, pm, touching);
        let tb = Instant::now();
        hist_src.clear();
        if FRICTION {
            hist.sources(touching, hist_src);
        }
        let record = *record_contacts;
        kernel::forces::<L, FRICTION, DAMPING>(
            &view,
            nlist,
            &hist.states,
            hist_src,
            touching,
            record,
            pair_out,
        );
        let tc = Instant::now();
        times.filter_s += (tb - ta).as_secs_f64();
        times.force_s += (tc - tb).as_secs_f64();
        let h = &mut particles.hot;
        let h_len = h.pos.len();
        let (force, torque) = (&mut h.force, &mut h.torque);
        let torques = FRICTION && config.rotation;
        let out = &*pair_out;
        let mut scatter_pass = || {
            if torques {
                scatter::<true>(out, force, torque, pm);
            } else {
                scatter::<false>(out, force, torque, pm);
            }
        };
        let mut bookkeeping = || {
            if FRICTION {
                // This step's histories replace last step's: pairs that stopped touching
                // lose theirs. The ones this pass read are kept aside (an edit between
                // steps recomputes this pass from them), their buffers reused.
                std::mem::swap(hist, hist_prev);
                out.collect_history(&mut hist.states);
                hist.pairs.clear();
                hist.pairs.extend_from_slice(touching);
            }
            stats.add_pairs(out, record.then_some(contacts));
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
        times.scatter_s += tc.elapsed().as_secs_f64();
    }
}
