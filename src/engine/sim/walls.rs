//! Rigid flat walls and their contacts with the spheres (a scalar pass over the particles
//! per wall: a scene has few walls and few wall contacts).

use super::ledger::ContactRecord;
use super::Simulation;
use crate::engine::contact::hertz_mindlin::{law, ContactInput, LawCoeffs, ShearState};
use crate::engine::kernel::parts::PairParts;
use crate::engine::real::{add, cross, dot, scale, sub};

/// An infinite rigid flat wall. `normal` points into the half-space the particles live in.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Wall {
    /// A point on the wall (m).
    pub point: [f64; 3],
    /// Unit normal into the particles' half-space.
    pub normal: [f64; 3],
    /// Wall velocity (m/s).
    pub velocity: [f64; 3],
    /// Index into the material table.
    pub material: u16,
}

impl Simulation {
    /// Sphere–wall contacts: the wall as a body of infinite mass and radius (R* = R, m* = m),
    /// with the model's parts `P` compiled in (as the pair pass's), and the contact
    /// records when `RECORD`.
    pub(super) fn wall_forces<P: PairParts, const RECORD: bool>(&mut self) {
        let dt = self.config.dt;
        if P::HISTORY {
            // The histories this pass reads are kept aside (as the pairs' are).
            std::mem::swap(&mut self.wall_hist, &mut self.wall_hist_prev);
        }
        let (h, c) = (&mut self.particles.hot, &self.particles.cold);
        let (vel, omega) = if self.config.predict_velocity {
            (&h.vel_pred, &h.omega_pred)
        } else {
            (&h.vel, &h.omega)
        };
        for (wk, w) in self.walls.iter().enumerate() {
            let mut total = [0.0; 3];
            let prev = &self.wall_hist_prev[wk];
            let hist = &mut self.wall_hist[wk];
            let n = w.normal;
            for i in 0..c.radius.len() {
                let gap = dot(sub(h.pos.get(i), w.point), n);
                let r = c.radius[i];
                if gap >= r {
                    if P::HISTORY {
                        hist.set(i, ShearState::default());
                    }
                    continue;
                }
                let overlap = r - gap;
                // The contact point lies on the wall plane.
                let a = gap;
                let mut vrel = sub(vel.get(i), w.velocity);
                if P::ROTATION {
                    vrel = sub(vrel, cross(scale(omega.get(i), a), n));
                }
                let inp = ContactInput {
                    n,
                    overlap,
                    r_eff: r,
                    m_eff: c.mass[i],
                    vrel,
                    dt,
                };
                let coeffs = self.table.get(c.material[i], w.material);
                let out = law::<f64, P>(&LawCoeffs::splat(coeffs), &inp, prev.get(i));
                if P::HISTORY {
                    let mut s = out.history;
                    if !P::DAMPING_HISTORY {
                        s.damping = [0.0; 3];
                    }
                    hist.set(i, s);
                }
                let f = out.force;
                h.force.add(i, f);
                total = add(total, f);
                if P::FRICTION && P::ROTATION {
                    h.torque.add(i, scale(cross(n, f), -a));
                }
                if P::LEDGER {
                    self.stats.add(
                        overlap / r,
                        out.elastic_energy,
                        out.damping_power_n,
                        out.damping_power_t,
                        out.slip_energy,
                        out.stiffness_energy,
                    );
                } else {
                    self.stats.contacts += 1;
                    self.stats.max_overlap_ratio = self.stats.max_overlap_ratio.max(overlap / r);
                }
                if RECORD {
                    let p = sub(h.pos.get(i), scale(n, a));
                    self.contacts.push(ContactRecord {
                        i: i as u32,
                        j: u32::MAX - wk as u32,
                        force: f,
                        point: p,
                        branch: scale(n, a),
                    });
                }
            }
            self.wall_force[wk] = total;
        }
    }
}
