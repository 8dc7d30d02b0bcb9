//! Rigid flat walls and their contacts with the spheres (a scalar pass over the particles
//! per wall: a scene has few walls and few wall contacts).

use super::ledger::ContactRecord;
use super::Simulation;
use crate::engine::contact::hertz_mindlin::{hertz_mindlin, ContactInput, ShearState};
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
    /// Sphere–wall contacts: the wall as a body of infinite mass and radius (R* = R, m* = m).
    pub(super) fn wall_forces<const FRICTION: bool, const DAMPING: bool>(&mut self) {
        let dt = self.config.dt;
        let rotation = self.config.rotation;
        if FRICTION {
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
                    if FRICTION {
                        hist.set(i, ShearState::default());
                    }
                    continue;
                }
                let overlap = r - gap;
                // The contact point lies on the wall plane.
                let a = gap;
                let mut vrel = sub(vel.get(i), w.velocity);
                if rotation {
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
                let out = hertz_mindlin::<FRICTION, DAMPING>(coeffs, &inp, prev.get(i));
                if FRICTION {
                    hist.set(i, out.history);
                }
                let f = out.force;
                h.force.add(i, f);
                total = add(total, f);
                if FRICTION && rotation {
                    h.torque.add(i, scale(cross(n, f), -a));
                }
                self.stats.add(
                    overlap / r,
                    out.elastic_energy,
                    out.damping_power_n,
                    out.damping_power_t,
                    out.slip_energy,
                    out.stiffness_energy,
                );
                if self.record_contacts {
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
