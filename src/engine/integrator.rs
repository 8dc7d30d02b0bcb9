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

use crate::engine::domain::Domain;
use crate::engine::neighbor::rebuild::excess2;
use crate::engine::neighbor::HorizontalFlow;
use crate::engine::real::Real;
use crate::engine::simd::Kernel;
use crate::engine::store::{Particles, Vec3Cols};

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

/// The rebuild test's inputs that [`kick_drift_motion`] takes: the positions at the last
/// build and the flow imposed since (see `NeighborList::motion`).
pub struct MotionTest<'a> {
    pub reference: &'a Vec3Cols,
    pub flow: &'a HorizontalFlow,
    /// Time since the build, at the end of this drift (s).
    pub elapsed: f64,
    pub domain: &'a Domain,
}

/// One part of [`kick_drift_motion`]'s translation: columns of the same particles.
struct KickDriftMotion<'a> {
    x: [&'a mut [f64]; 3],
    v: [&'a mut [f64]; 3],
    f: [&'a [f64]; 3],
    inv_mass: &'a [f64],
    r: [&'a [f64]; 3],
    hdt: f64,
    dt: f64,
    test: &'a MotionTest<'a>,
}

impl Kernel for KickDriftMotion<'_> {
    type Out = f64;
    /// Per element the arithmetic of [`kick_drift_col`] (v += f·w·s, then x += v·dt), then
    /// the new position's [`excess2`]; the largest of these is returned (a maximum, exact
    /// in any order).
    #[inline(always)]
    fn run<L: Real>(self) -> f64 {
        let KickDriftMotion {
            x: [x0, x1, x2],
            v: [v0, v1, v2],
            f: [f0, f1, f2],
            inv_mass,
            r: [r0, r1, r2],
            hdt,
            dt,
            test,
        } = self;
        let (flow, elapsed, domain) = (test.flow, test.elapsed, test.domain);
        let n = inv_mass.len();
        let w = L::WIDTH;
        let full = n / w * w;
        let (s, d) = (L::splat(hdt), L::splat(dt));
        let mut acc = L::splat(0.0);
        // Written out per component, not as a loop over borrowed columns (the kernel's
        // inner loop, compiled with the lane type's CPU features).
        for i in (0..full).step_by(w) {
            let m = L::load(inv_mass, i);
            let u0 = L::load(v0, i) + L::load(f0, i) * m * s;
            let u1 = L::load(v1, i) + L::load(f1, i) * m * s;
            let u2 = L::load(v2, i) + L::load(f2, i) * m * s;
            let p = [
                L::load(x0, i) + u0 * d,
                L::load(x1, i) + u1 * d,
                L::load(x2, i) + u2 * d,
            ];
            u0.store(v0, i);
            u1.store(v1, i);
            u2.store(v2, i);
            p[0].store(x0, i);
            p[1].store(x1, i);
            p[2].store(x2, i);
            let r = [L::load(r0, i), L::load(r1, i), L::load(r2, i)];
            acc = acc.max(excess2(p, r, flow, elapsed, domain));
        }
        let mut e2 = (0..w).map(|l| acc.lane(l)).fold(0.0, f64::max);
        for i in full..n {
            v0[i] += f0[i] * inv_mass[i] * hdt;
            v1[i] += f1[i] * inv_mass[i] * hdt;
            v2[i] += f2[i] * inv_mass[i] * hdt;
            x0[i] += v0[i] * dt;
            x1[i] += v1[i] * dt;
            x2[i] += v2[i] * dt;
            let p = [x0[i], x1[i], x2[i]];
            e2 = e2.max(excess2(p, [r0[i], r1[i], r2[i]], flow, elapsed, domain));
        }
        e2
    }
}

/// [`kick_drift`] with the rebuild test fused into its translation: one pass over the
/// columns kicks, drifts and measures each particle's excess displacement since the
/// build. The same bits as `kick_drift` and then `NeighborList::motion`; returns the
/// largest squared excess displacement. The parts run in parallel with `par`.
pub fn kick_drift_motion<L: Real>(
    p: &mut Particles,
    dt: f64,
    rotation: bool,
    predict: bool,
    par: bool,
    test: &MotionTest,
) -> f64 {
    let hdt = 0.5 * dt;
    let (h, c) = (&mut p.hot, &p.cold);
    assert_eq!(
        test.reference.len(),
        c.inv_mass.len(),
        "one reference per particle"
    );
    let [x0, x1, x2] = h.pos.cols_mut();
    let [v0, v1, v2] = h.vel.cols_mut();
    let [f0, f1, f2] = h.force.cols();
    let [r0, r1, r2] = test.reference.cols();
    let chunk = if par { CHUNK } else { c.inv_mass.len().max(1) };
    let parts: Vec<KickDriftMotion> = x0
        .chunks_mut(chunk)
        .zip(x1.chunks_mut(chunk))
        .zip(x2.chunks_mut(chunk))
        .zip(v0.chunks_mut(chunk))
        .zip(v1.chunks_mut(chunk))
        .zip(v2.chunks_mut(chunk))
        .enumerate()
        .map(|(k, (((((x0, x1), x2), v0), v1), v2))| {
            let at = k * chunk..(k * chunk + x0.len());
            KickDriftMotion {
                x: [x0, x1, x2],
                v: [v0, v1, v2],
                f: [&f0[at.clone()], &f1[at.clone()], &f2[at.clone()]],
                inv_mass: &c.inv_mass[at.clone()],
                r: [&r0[at.clone()], &r1[at.clone()], &r2[at]],
                hdt,
                dt,
                test,
            }
        })
        .collect();
    let e2 = if par {
        parts
            .into_par_iter()
            .map(L::launch)
            .reduce(|| 0.0, f64::max)
    } else {
        parts.into_iter().map(L::launch).fold(0.0, f64::max)
    };
    rotate_predict(p, hdt, rotation, predict, par);
    e2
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
    rotate_predict(p, hdt, rotation, predict, par);
}

/// The rest of the first half after the translation: ω += T/I dt/2 with `rotation`, and
/// with `predict` the end-of-step prediction (from the kicked velocities).
fn rotate_predict(p: &mut Particles, hdt: f64, rotation: bool, predict: bool, par: bool) {
    let (h, c) = (&mut p.hot, &p.cold);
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
    let h = &p.hot;
    let part = |ids: &[u32]| {
        let mut w = 0.0;
        for &i in ids {
            let i = i as usize;
            w -= h.force.x[i] * h.vel.x[i] + h.force.y[i] * h.vel.y[i] + h.force.z[i] * h.vel.z[i];
            w -= h.torque.x[i] * h.omega.x[i]
                + h.torque.y[i] * h.omega.y[i]
                + h.torque.z[i] * h.omega.z[i];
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

    /// The fused kick, drift and rebuild test gives the bits of the kick and drift, then
    /// the scalar excess displacement's maximum: on every lane type this CPU has, serially
    /// and in parts on two threads, over a periodic box with a sheared reference flow and
    /// a particle count that is not a whole number of blocks.
    #[test]
    fn the_fused_pass_is_the_kick_the_drift_and_the_motion_test() {
        use crate::engine::simd::SimdPath;
        let mut rng = Rng::new(5);
        let domain = Domain::new([0.0; 3], [0.3, 0.25, 0.4], [true, true, false]).unwrap();
        let flow = HorizontalFlow {
            u0: [-2.0, 0.1],
            z0: 0.2,
            gradient: [15.0, -1.0],
        };
        let n = 2 * CHUNK + 37;
        let mut p = Particles::new();
        let mut reference = Vec3Cols::zeros(n);
        for i in 0..n {
            let x = [
                rng.range(0.0, 0.3),
                rng.range(0.0, 0.25),
                rng.range(0.0, 0.4),
            ];
            p.push(ParticleInit {
                pos: x,
                vel: [
                    rng.range(-3.0, 3.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                ],
                omega: [0.0; 3],
                radius: 0.01,
                density: 1000.0,
                kind: if i % 7 == 0 {
                    Kind::Kinematic
                } else {
                    Kind::Free
                },
                material: 0,
                group: 0,
            });
            p.hot.force.set(
                i,
                [
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                ],
            );
            // Some reference positions on the far side of a periodic face.
            let shift = if i % 5 == 0 { 0.3 } else { 0.0 };
            reference.set(i, [x[0] + shift - 1e-3, x[1] + 2e-3, x[2] - 1e-3]);
        }
        let (dt, elapsed) = (1e-4, 3e-3);
        let mut want = p.clone();
        kick_drift(&mut want, dt, false, false, false);
        let mut e2_want = 0.0_f64;
        for i in 0..n {
            let e2 = excess2::<f64>(
                want.hot.pos.get(i),
                reference.get(i),
                &flow,
                elapsed,
                &domain,
            );
            e2_want = e2_want.max(e2);
        }
        assert!(e2_want > 0.0);
        let test = MotionTest {
            reference: &reference,
            flow: &flow,
            elapsed,
            domain: &domain,
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let check = |name: &str, run: &(dyn Fn(&mut Particles, bool) -> f64 + Sync)| {
            for par in [false, true] {
                let mut got = p.clone();
                let e2 = pool.install(|| run(&mut got, par));
                assert_eq!(e2.to_bits(), e2_want.to_bits(), "{name}, par {par}");
                for i in 0..n {
                    for (a, b) in [
                        (got.hot.pos.get(i), want.hot.pos.get(i)),
                        (got.hot.vel.get(i), want.hot.vel.get(i)),
                    ] {
                        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{name} {i}");
                    }
                }
            }
        };
        check("scalar", &|q, par| {
            kick_drift_motion::<f64>(q, dt, false, false, par, &test)
        });
        check("baseline lanes", &|q, par| {
            kick_drift_motion::<crate::engine::real::SimdReal>(q, dt, false, false, par, &test)
        });
        #[cfg(target_arch = "x86_64")]
        {
            if SimdPath::Avx2.available() {
                check("avx2", &|q, par| {
                    kick_drift_motion::<crate::engine::simd::avx2::F64x8>(
                        q, dt, false, false, par, &test,
                    )
                });
            }
            if SimdPath::Avx512.available() {
                check("avx512", &|q, par| {
                    kick_drift_motion::<crate::engine::simd::avx512::F64x8>(
                        q, dt, false, false, par, &test,
                    )
                });
            }
        }
    }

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
