//! Velocity Verlet (kick–drift–kick) for translation and rotation of spheres.
//!
//! Why velocity Verlet: it is symplectic and time reversible for the conservative part of
//! the law, so with ε = 1 and μ = 0 the energy error stays bounded (no drift) — the
//! conservation test relies on that — and it has the same one-force-evaluation cost per
//! step as leapfrog while keeping positions and velocities at the same instant, which
//! the measurements and the energy audit need.
//!
//! Velocity-dependent forces (dashpots, the tangential increment vt dt) need the velocity
//! at the end of the step, which velocity Verlet only knows after the forces. LAMMPS's
//! `fix nve/sphere` uses the half-step velocity, a first-order error that grows with the
//! damping. With `predict` on they see the prediction v(t+dt/2) + F(t) dt/(2m) instead
//! (Groot & Warren's 1997 modified velocity Verlet, λ = 1/2), second order for smooth
//! forces. Measured, it does not pay here and is off by default: the error is set by the
//! contact's non-smooth onset (the δ^{1/4} dashpot switches on within a step), and with
//! the prediction the restitution error at 200 steps per contact went from −1.0e-3 to
//! +1.9e-3 (ε = 0.3) and from +2.3e-4 to +3.7e-4 (ε = 0.75), and the seed-dense energy
//! audit from 5.9e-3 to −1.7e-2 at 50 steps per contact.
//!
//! Spheres need no orientation: only the angular velocity ω is integrated.

use rayon::prelude::*;

use crate::engine::store::Particles;

/// Chunk length of the parallel column updates; below `parallel_min` particles they run
/// serially. Each element is updated independently, so the result is the same.
const CHUNK: usize = 4096;

/// dst[i] += a[i] · b[i] · s, as written: a multiply, a multiply and an add, rounded each
/// (no fused multiply-add, so the bits do not depend on the CPU).
fn add_product_cols(dst: &mut [f64], a: &[f64], b: &[f64], s: f64, par: bool) {
    let body = |(d, (a, b)): (&mut [f64], (&[f64], &[f64]))| {
        for ((di, ai), bi) in d.iter_mut().zip(a).zip(b) {
            *di += ai * bi * s;
        }
    };
    if par {
        dst.par_chunks_mut(CHUNK)
            .zip(a.par_chunks(CHUNK).zip(b.par_chunks(CHUNK)))
            .for_each(body);
    } else {
        body((dst, (a, b)));
    }
}

/// dst[i] = v[i] + a[i] · b[i] · s.
fn predict_cols(dst: &mut [f64], v: &[f64], a: &[f64], b: &[f64], s: f64) {
    for (((di, vi), ai), bi) in dst.iter_mut().zip(v).zip(a).zip(b) {
        *di = vi + ai * bi * s;
    }
}

/// v[i] += f[i] · w[i] · s, then x[i] += v[i] · dt.
fn kick_drift_col(x: &mut [f64], v: &mut [f64], f: &[f64], w: &[f64], s: f64, dt: f64, par: bool) {
    let body = |x: &mut [f64], v: &mut [f64], f: &[f64], w: &[f64]| {
        for (((xi, vi), fi), wi) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(w) {
            *vi += fi * wi * s;
            *xi += *vi * dt;
        }
    };
    if par {
        x.par_chunks_mut(CHUNK)
            .zip(v.par_chunks_mut(CHUNK))
            .zip(f.par_chunks(CHUNK).zip(w.par_chunks(CHUNK)))
            .for_each(|((x, v), (f, w))| body(x, v, f, w));
    } else {
        body(x, v, f, w);
    }
}

/// First half: v += F/m dt/2, ω += T/I dt/2 (free particles), then x += v dt (all);
/// with `predict`, also the end-of-step prediction v + F/m dt/2 for the force pass.
pub fn kick_drift(p: &mut Particles, dt: f64, rotation: bool, predict: bool, par: bool) {
    let hdt = 0.5 * dt;
    let (h, c) = (&mut p.hot, &p.cold);
    // Kick and drift fused per component (one pass reads the velocity once); the same
    // arithmetic per element as a kick pass then a drift pass.
    for (pos, vel, force) in [
        (&mut h.pos.x, &mut h.vel.x, &h.force.x),
        (&mut h.pos.y, &mut h.vel.y, &h.force.y),
        (&mut h.pos.z, &mut h.vel.z, &h.force.z),
    ] {
        kick_drift_col(pos, vel, force, &c.inv_mass, hdt, dt, par);
    }
    if rotation {
        add_product_cols(&mut h.omega.x, &h.torque.x, &c.inv_inertia, hdt, par);
        add_product_cols(&mut h.omega.y, &h.torque.y, &c.inv_inertia, hdt, par);
        add_product_cols(&mut h.omega.z, &h.torque.z, &c.inv_inertia, hdt, par);
    }
    if predict {
        predict_cols(&mut h.vel_pred.x, &h.vel.x, &h.force.x, &c.inv_mass, hdt);
        predict_cols(&mut h.vel_pred.y, &h.vel.y, &h.force.y, &c.inv_mass, hdt);
        predict_cols(&mut h.vel_pred.z, &h.vel.z, &h.force.z, &c.inv_mass, hdt);
        if rotation {
            predict_cols(
                &mut h.omega_pred.x,
                &h.omega.x,
                &h.torque.x,
                &c.inv_inertia,
                hdt,
            );
            predict_cols(
                &mut h.omega_pred.y,
                &h.omega.y,
                &h.torque.y,
                &c.inv_inertia,
                hdt,
            );
            predict_cols(
                &mut h.omega_pred.z,
                &h.omega.z,
                &h.torque.z,
                &c.inv_inertia,
                hdt,
            );
        }
    }
}

/// v += F/m dt/2 and ω += T/I dt/2. Kinematic particles have inv_mass = inv_inertia = 0,
/// so they keep their prescribed velocity without a branch.
pub fn half_kick(p: &mut Particles, dt: f64, rotation: bool, par: bool) {
    let hdt = 0.5 * dt;
    let (h, c) = (&mut p.hot, &p.cold);
    add_product_cols(&mut h.vel.x, &h.force.x, &c.inv_mass, hdt, par);
    add_product_cols(&mut h.vel.y, &h.force.y, &c.inv_mass, hdt, par);
    add_product_cols(&mut h.vel.z, &h.force.z, &c.inv_mass, hdt, par);
    if rotation {
        add_product_cols(&mut h.omega.x, &h.torque.x, &c.inv_inertia, hdt, par);
        add_product_cols(&mut h.omega.y, &h.torque.y, &c.inv_inertia, hdt, par);
        add_product_cols(&mut h.omega.z, &h.torque.z, &c.inv_inertia, hdt, par);
    }
}

/// Kinematic particles per part of [`kinematic_power`]'s sum.
pub const POWER_CHUNK: usize = 2048;

/// Power the prescribed motion of kinematic particles puts into the rest, −Σ (F·v + T·ω)
/// over the kinematic particles listed in `kinematic` (the agent holding them on their
/// path supplies −F).
///
/// A fixed-order sum: parts of [`POWER_CHUNK`] particles, each summed in list order, then
/// the parts' sums in order, so the bits do not depend on the thread count; the parts in
/// parallel with `par`. Up to `POWER_CHUNK` particles (every seed cell) it is the plain
/// sum in list order.
pub fn kinematic_power(p: &Particles, kinematic: &[u32], par: bool) -> f64 {
    let part = |ids: &[u32]| {
        let mut w = 0.0;
        for &i in ids {
            let [fv, tw] = power_terms(p, i as usize);
            w -= fv;
            w -= tw;
        }
        w
    };
    if kinematic.len() <= POWER_CHUNK {
        return part(kinematic);
    }
    let parts: Vec<f64> = if par {
        kinematic.par_chunks(POWER_CHUNK).map(part).collect()
    } else {
        kinematic.chunks(POWER_CHUNK).map(part).collect()
    };
    parts[1..].iter().fold(parts[0], |a, &b| a + b)
}

/// Particle `i`'s two terms of the kinematic power, F·v and T·ω.
#[inline(always)]
fn power_terms(p: &Particles, i: usize) -> [f64; 2] {
    let h = &p.hot;
    [
        h.force.x[i] * h.vel.x[i] + h.force.y[i] * h.vel.y[i] + h.force.z[i] * h.vel.z[i],
        h.torque.x[i] * h.omega.x[i] + h.torque.y[i] * h.omega.y[i] + h.torque.z[i] * h.omega.z[i],
    ]
}

/// The roofline's floors of the integration and of the kinematic power
/// ([`crate::engine::sim::Simulation::roofline`]): the same memory traffic with the
/// arithmetic taken out, one thread.
pub mod floors {
    use super::power_terms as terms;
    use crate::engine::store::Particles;

    /// Values read and written per particle by one [`super::kick_drift`] and one
    /// [`super::half_kick`] (a read-modify-write counts once each way).
    pub fn values_moved(rotation: bool, predict: bool) -> (usize, usize) {
        // Kick–drift per axis: x and v read and written, F and 1/m read. A kick per axis:
        // the velocity (or spin) read and written, the force (or torque) and the inverse
        // mass (or inertia) read; a prediction writes instead of updating.
        let (mut r, mut w) = (3 * 4 + 3 * 3, 3 * 2 + 3);
        if rotation {
            (r, w) = (r + 2 * 3 * 3, w + 2 * 3);
        }
        if predict {
            let axes = if rotation { 6 } else { 3 };
            (r, w) = (r + 3 * axes, w + axes);
        }
        (r, w)
    }

    /// [`super::kick_drift`] then [`super::half_kick`] over the same columns, each product
    /// `a · b · s` replaced by `a + b`: the two passes' loads and stores, nothing else
    /// (the columns are left holding sums, so run it on a copy).
    pub fn integration_traffic(p: &mut Particles, rotation: bool, predict: bool) {
        let (h, c) = (&mut p.hot, &p.cold);
        let add = |d: &mut [f64], a: &[f64], b: &[f64]| {
            for ((d, a), b) in d.iter_mut().zip(a).zip(b) {
                *d += a + b;
            }
        };
        for (x, v, f) in [
            (&mut h.pos.x, &mut h.vel.x, &h.force.x),
            (&mut h.pos.y, &mut h.vel.y, &h.force.y),
            (&mut h.pos.z, &mut h.vel.z, &h.force.z),
        ] {
            for (((x, v), f), m) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(&c.inv_mass) {
                *v += f + m;
                *x += *v;
            }
        }
        if rotation {
            add(&mut h.omega.x, &h.torque.x, &c.inv_inertia);
            add(&mut h.omega.y, &h.torque.y, &c.inv_inertia);
            add(&mut h.omega.z, &h.torque.z, &c.inv_inertia);
        }
        if predict {
            let predict = |d: &mut [f64], v: &[f64], a: &[f64], b: &[f64]| {
                for (((d, v), a), b) in d.iter_mut().zip(v).zip(a).zip(b) {
                    *d = v + a + b;
                }
            };
            predict(&mut h.vel_pred.x, &h.vel.x, &h.force.x, &c.inv_mass);
            predict(&mut h.vel_pred.y, &h.vel.y, &h.force.y, &c.inv_mass);
            predict(&mut h.vel_pred.z, &h.vel.z, &h.force.z, &c.inv_mass);
            if rotation {
                predict(&mut h.omega_pred.x, &h.omega.x, &h.torque.x, &c.inv_inertia);
                predict(&mut h.omega_pred.y, &h.omega.y, &h.torque.y, &c.inv_inertia);
                predict(&mut h.omega_pred.z, &h.omega.z, &h.torque.z, &c.inv_inertia);
            }
        }
        add(&mut h.vel.x, &h.force.x, &c.inv_mass);
        add(&mut h.vel.y, &h.force.y, &c.inv_mass);
        add(&mut h.vel.z, &h.force.z, &c.inv_mass);
        if rotation {
            add(&mut h.omega.x, &h.torque.x, &c.inv_inertia);
            add(&mut h.omega.y, &h.torque.y, &c.inv_inertia);
            add(&mut h.omega.z, &h.torque.z, &c.inv_inertia);
        }
    }

    /// The kinematic power's loads and products alone: every listed particle's terms,
    /// summed into eight independent sums (particles taken eight at a time), so no
    /// subtraction waits on the last.
    pub fn power_loads(p: &Particles, kinematic: &[u32]) -> f64 {
        let mut acc = [0.0; 8];
        let blocks = kinematic.chunks_exact(8);
        let tail = blocks.remainder();
        for b in blocks {
            for l in 0..8 {
                let [a, t] = terms(p, b[l] as usize);
                acc[l] -= a;
                acc[l] -= t;
            }
        }
        for (l, &i) in tail.iter().enumerate() {
            let [a, t] = terms(p, i as usize);
            acc[l] -= a;
            acc[l] -= t;
        }
        acc.iter().sum()
    }

    /// Every listed particle's two terms, in list order (the input of [`power_chain`]).
    pub fn power_terms(p: &Particles, kinematic: &[u32], out: &mut Vec<[f64; 2]>) {
        out.clear();
        out.extend(kinematic.iter().map(|&i| terms(p, i as usize)));
    }

    /// The kinematic power's chain alone: its two dependent subtractions per particle in
    /// list order, on terms read from one contiguous array.
    pub fn power_chain(terms: &[[f64; 2]]) -> f64 {
        let mut w = 0.0;
        for t in terms {
            w -= t[0];
            w -= t[1];
        }
        w
    }
}

/// PFC's local (non-viscous) damping (Cundall 1987; PFC3D's ball `damp`): every free
/// particle's force component F_k becomes F_k − α |F_k| sign(v_k), and with `rotation` its
/// torque component T_k − α |T_k| sign(ω_k), v and ω as they are when the forces are
/// evaluated (the half step, as the dashpots read them). sign(0) = 0, so a particle at
/// rest is not held. It damps towards rest in the lab frame, not relative to the flow.
/// Returns the power it dissipates, −Σ F_d·v − Σ T_d·ω (≥ 0), summed in index order.
pub fn local_damping(p: &mut Particles, alpha: f64, rotation: bool) -> f64 {
    let (h, c) = (&mut p.hot, &p.cold);
    let sign = |v: f64| {
        if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        }
    };
    // One component: F − α|F| sign(v), and the power it takes out.
    let damp = |f: &mut f64, v: f64| {
        let d = -alpha * f.abs() * sign(v);
        *f += d;
        -d * v
    };
    let mut power = 0.0;
    for i in 0..c.kind.len() {
        if c.kind[i] != crate::engine::store::Kind::Free {
            continue;
        }
        power += damp(&mut h.force.x[i], h.vel.x[i]);
        power += damp(&mut h.force.y[i], h.vel.y[i]);
        power += damp(&mut h.force.z[i], h.vel.z[i]);
        if rotation {
            power += damp(&mut h.torque.x[i], h.omega.x[i]);
            power += damp(&mut h.torque.y[i], h.omega.y[i]);
            power += damp(&mut h.torque.z[i], h.omega.z[i]);
        }
    }
    power
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::rng::Rng;
    use crate::engine::store::{Kind, ParticleInit};

    /// The kinematic power over several parts: the same bits serially and in parallel on
    /// two threads (the parts and their order do not depend on the split), and within
    /// 1e-12 of the plain sum in list order (the two orders round differently, by at
    /// most a few ulps of the terms' magnitude each: 5000 terms of order 1).
    #[test]
    fn the_power_sum_is_the_same_on_any_thread_count() {
        let mut rng = Rng::new(11);
        let mut p = Particles::new();
        let n = 2 * POWER_CHUNK + 904;
        for _ in 0..n {
            let v = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ];
            p.push(ParticleInit {
                pos: [0.0; 3],
                vel: v,
                omega: v.map(|x| 3.0 * x),
                radius: 0.001,
                density: 1000.0,
                kind: Kind::Kinematic,
                material: 0,
                group: 0,
            });
        }
        for i in 0..n {
            let f = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ];
            p.hot.force.set(i, f);
            p.hot.torque.set(i, f.map(|x| 0.1 * x));
        }
        let ids: Vec<u32> = (0..n as u32).collect();
        let serial = kinematic_power(&p, &ids, false);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let par = pool.install(|| kinematic_power(&p, &ids, true));
        assert_eq!(par.to_bits(), serial.to_bits());
        let plain = kinematic_power(&p, &ids[..POWER_CHUNK], false)
            + ids[POWER_CHUNK..]
                .iter()
                .map(|&i| {
                    let i = i as usize;
                    let (f, v) = (p.hot.force.get(i), p.hot.vel.get(i));
                    let (t, w) = (p.hot.torque.get(i), p.hot.omega.get(i));
                    -(f[0] * v[0] + f[1] * v[1] + f[2] * v[2])
                        - (t[0] * w[0] + t[1] * w[1] + t[2] * w[2])
                })
                .sum::<f64>();
        assert!(
            (par - plain).abs() < 1e-12 * n as f64,
            "{par} against {plain}"
        );
        // Up to one part: the plain sum, bit for bit.
        let one = &ids[..POWER_CHUNK];
        assert_eq!(
            pool.install(|| kinematic_power(&p, one, true)).to_bits(),
            kinematic_power(&p, one, false).to_bits()
        );
    }
}
