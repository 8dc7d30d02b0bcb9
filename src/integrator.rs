//! Velocity Verlet (kick–drift–kick) for translation and rotation of spheres.
//!
//! Why velocity Verlet: it is symplectic and time reversible for the conservative part of
//! the law, so with ε = 1 and μ = 0 the energy error stays bounded (no drift) — the
//! conservation test relies on that — and it has the same one-force-evaluation cost per
//! step as leapfrog while keeping positions and velocities at the same instant, which
//! the measurements and the energy audit need. Velocity-dependent forces (dashpots, the
//! tangential increment vt dt) are evaluated with the half-step velocity, as in LAMMPS's
//! `fix nve/sphere`.
//!
//! Spheres need no orientation: only the angular velocity ω is integrated.

use crate::store::{Kind, Particles};

/// First half: v += F/m dt/2, ω += T/I dt/2 (free particles), then x += v dt (all).
pub fn kick_drift(p: &mut Particles, dt: f64, rotation: bool) {
    half_kick(p, dt, rotation);
    let h = &mut p.hot;
    for (x, v) in [
        (&mut h.pos.x, &h.vel.x),
        (&mut h.pos.y, &h.vel.y),
        (&mut h.pos.z, &h.vel.z),
    ] {
        for (xi, vi) in x.iter_mut().zip(v.iter()) {
            *xi += vi * dt;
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
/// over kinematic particles (the agent holding them on their path supplies −F).
pub fn kinematic_power(p: &Particles) -> f64 {
    let (h, c) = (&p.hot, &p.cold);
    let mut w = 0.0;
    for i in 0..p.len() {
        if c.kind[i] == Kind::Kinematic {
            w -= h.force.x[i] * h.vel.x[i] + h.force.y[i] * h.vel.y[i] + h.force.z[i] * h.vel.z[i];
            w -= h.torque.x[i] * h.omega.x[i]
                + h.torque.y[i] * h.omega.y[i]
                + h.torque.z[i] * h.omega.z[i];
        }
    }
    w
}
