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

use crate::store::Particles;

/// First half: v += F/m dt/2, ω += T/I dt/2 (free particles), then x += v dt (all);
/// with `predict`, also the end-of-step prediction v + F/m dt/2 for the force pass.
pub fn kick_drift(p: &mut Particles, dt: f64, rotation: bool, predict: bool) {
    half_kick(p, dt, rotation);
    let hdt = 0.5 * dt;
    let (h, c) = (&mut p.hot, &p.cold);
    for (x, v, vp, f) in [
        (&mut h.pos.x, &h.vel.x, &mut h.vel_pred.x, &h.force.x),
        (&mut h.pos.y, &h.vel.y, &mut h.vel_pred.y, &h.force.y),
        (&mut h.pos.z, &h.vel.z, &mut h.vel_pred.z, &h.force.z),
    ] {
        for (xi, vi) in x.iter_mut().zip(v.iter()) {
            *xi += vi * dt;
        }
        if predict {
            for (((pi, vi), fi), im) in vp.iter_mut().zip(v).zip(f).zip(&c.inv_mass) {
                *pi = vi + fi * im * hdt;
            }
        }
    }
    if predict && rotation {
        for (w, wp, t) in [
            (&h.omega.x, &mut h.omega_pred.x, &h.torque.x),
            (&h.omega.y, &mut h.omega_pred.y, &h.torque.y),
            (&h.omega.z, &mut h.omega_pred.z, &h.torque.z),
        ] {
            for (((pi, wi), ti), ii) in wp.iter_mut().zip(w).zip(t).zip(&c.inv_inertia) {
                *pi = wi + ti * ii * hdt;
            }
        }
    }
}

/// v += F/m dt/2 and ω += T/I dt/2. Kinematic particles have inv_mass = inv_inertia = 0,
/// so they keep their prescribed velocity without a branch.
pub fn half_kick(p: &mut Particles, dt: f64, rotation: bool) {
    let hdt = 0.5 * dt;
    let (h, c) = (&mut p.hot, &p.cold);
    for (v, f) in [
        (&mut h.vel.x, &h.force.x),
        (&mut h.vel.y, &h.force.y),
        (&mut h.vel.z, &h.force.z),
    ] {
        for ((vi, fi), im) in v.iter_mut().zip(f.iter()).zip(c.inv_mass.iter()) {
            *vi += fi * im * hdt;
        }
    }
    if rotation {
        for (w, t) in [
            (&mut h.omega.x, &h.torque.x),
            (&mut h.omega.y, &h.torque.y),
            (&mut h.omega.z, &h.torque.z),
        ] {
            for ((wi, ti), ii) in w.iter_mut().zip(t.iter()).zip(c.inv_inertia.iter()) {
                *wi += ti * ii * hdt;
            }
        }
    }
}

/// Power the prescribed motion of kinematic particles puts into the rest, −Σ (F·v + T·ω)
/// over the kinematic particles listed in `kinematic` (the agent holding them on their
/// path supplies −F).
pub fn kinematic_power(p: &Particles, kinematic: &[u32]) -> f64 {
    let h = &p.hot;
    let mut w = 0.0;
    for &i in kinematic {
        let i = i as usize;
        w -= h.force.x[i] * h.vel.x[i] + h.force.y[i] * h.vel.y[i] + h.force.z[i] * h.vel.z[i];
        w -= h.torque.x[i] * h.omega.x[i]
            + h.torque.y[i] * h.omega.y[i]
            + h.torque.z[i] * h.omega.z[i];
    }
    w
}
