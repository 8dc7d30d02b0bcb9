//! Structure-of-arrays particle store.
//!
//! Every per-particle quantity is its own contiguous `Vec<f64>` (one column per Cartesian
//! component), so the step loop streams only the columns it needs, a SIMD kernel can load
//! lanes directly, and an embedding program can borrow any column as a plain `&[f64]`
//! (or as bytes through `bytemuck`) without a copy. Vector arithmetic on `[f64; 3]` is
//! [`crate::engine::real`]'s, the one set of helpers for scalars and lanes.
//!
//! Hot columns (touched every step: position, velocity, spin, force, torque) live in
//! [`Hot`]; cold ones (radius, mass, inertia, kind, material, id) in [`Cold`], which the
//! step reads but rarely writes.

use crate::engine::real::dot;

/// Three columns, one per Cartesian component.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Vec3Cols {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
}

impl Vec3Cols {
    pub fn zeros(n: usize) -> Self {
        Self {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    #[inline]
    pub fn get(&self, i: usize) -> [f64; 3] {
        [self.x[i], self.y[i], self.z[i]]
    }

    #[inline]
    pub fn set(&mut self, i: usize, v: [f64; 3]) {
        self.x[i] = v[0];
        self.y[i] = v[1];
        self.z[i] = v[2];
    }

    #[inline]
    pub fn add(&mut self, i: usize, v: [f64; 3]) {
        self.x[i] += v[0];
        self.y[i] += v[1];
        self.z[i] += v[2];
    }

    pub fn push(&mut self, v: [f64; 3]) {
        self.x.push(v[0]);
        self.y.push(v[1]);
        self.z.push(v[2]);
    }

    pub fn fill(&mut self, v: f64) {
        self.x.fill(v);
        self.y.fill(v);
        self.z.fill(v);
    }

    /// The three columns as mutable slices at once.
    pub fn cols_mut(&mut self) -> [&mut [f64]; 3] {
        [&mut self.x, &mut self.y, &mut self.z]
    }

    pub fn cols(&self) -> [&[f64]; 3] {
        [&self.x, &self.y, &self.z]
    }
}

/// How a particle moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Kind {
    /// Integrated from the forces on it.
    Free = 0,
    /// Moved by a prescribed velocity (a platform particle); forces on it are recorded
    /// but do not change its motion.
    Kinematic = 1,
}

/// Per-particle data the step loop touches every step.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hot {
    pub pos: Vec3Cols,
    pub vel: Vec3Cols,
    pub omega: Vec3Cols,
    /// Velocity and spin predicted at the end of the step, v(t+dt/2) + F(t) dt/(2m), for
    /// the velocity-dependent forces (the integrator writes them).
    pub vel_pred: Vec3Cols,
    pub omega_pred: Vec3Cols,
    pub force: Vec3Cols,
    pub torque: Vec3Cols,
}

/// Per-particle data that changes rarely.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cold {
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    /// Moment of inertia of a solid sphere, (2/5) m r².
    pub inertia: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    pub kind: Vec<Kind>,
    /// Index into the simulation's material table.
    pub material: Vec<u16>,
    /// Group label (e.g. 0 flow, 1 bottom platform, 2 top platform), set by the scene.
    pub group: Vec<u16>,
    /// Stable identity: survives reorders, used for contact history and output.
    pub id: Vec<u32>,
}

/// The particle store. Indices are positions in the current order; `cold.id` is stable.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    pub hot: Hot,
    pub cold: Cold,
}

/// What is needed to add one particle.
#[derive(Clone, Copy, Debug)]
pub struct ParticleInit {
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    pub omega: [f64; 3],
    pub radius: f64,
    pub density: f64,
    pub kind: Kind,
    pub material: u16,
    pub group: u16,
}

impl Particles {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn len(&self) -> usize {
        self.cold.radius.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Append a particle; its id is its index at insertion.
    pub fn push(&mut self, p: ParticleInit) -> usize {
        let i = self.len();
        let r = p.radius;
        let m = p.density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let inertia = 0.4 * m * r * r;
        self.hot.pos.push(p.pos);
        self.hot.vel.push(p.vel);
        self.hot.omega.push(p.omega);
        self.hot.vel_pred.push(p.vel);
        self.hot.omega_pred.push(p.omega);
        self.hot.force.push([0.0; 3]);
        self.hot.torque.push([0.0; 3]);
        let c = &mut self.cold;
        c.radius.push(r);
        c.mass.push(m);
        c.inertia.push(inertia);
        let free = p.kind == Kind::Free;
        c.inv_mass.push(if free { 1.0 / m } else { 0.0 });
        c.inv_inertia.push(if free { 1.0 / inertia } else { 0.0 });
        c.kind.push(p.kind);
        c.material.push(p.material);
        c.group.push(p.group);
        c.id.push(i as u32);
        i
    }

    /// Reorder every column so that new index `k` holds old particle `order[k]` (the
    /// columns in parallel for large stores; the result is the same).
    pub fn permute(&mut self, order: &[usize]) {
        assert_eq!(order.len(), self.len(), "permutation length");
        let h = &mut self.hot;
        let c = &mut self.cold;
        let mut cols: Vec<&mut Vec<f64>> = Vec::with_capacity(26);
        for v in [
            &mut h.pos,
            &mut h.vel,
            &mut h.omega,
            &mut h.vel_pred,
            &mut h.omega_pred,
            &mut h.force,
            &mut h.torque,
        ] {
            cols.extend([&mut v.x, &mut v.y, &mut v.z]);
        }
        cols.extend([
            &mut c.radius,
            &mut c.mass,
            &mut c.inv_mass,
            &mut c.inertia,
            &mut c.inv_inertia,
        ]);
        // Each column through a scratch buffer that then takes the column's old storage,
        // so a rebuild allocates (and page-faults) once per task, not once per column.
        let permuted = |scratch: &mut Vec<f64>, col: &mut &mut Vec<f64>| {
            scratch.clear();
            scratch.extend(order.iter().map(|&o| col[o]));
            std::mem::swap(*col, scratch);
        };
        if order.len() >= PERMUTE_PARALLEL_MIN {
            use rayon::prelude::*;
            cols.par_iter_mut().for_each_init(Vec::new, permuted);
        } else {
            let mut scratch = Vec::new();
            cols.iter_mut().for_each(|c| permuted(&mut scratch, c));
        }
        c.kind = order.iter().map(|&o| c.kind[o]).collect();
        c.material = order.iter().map(|&o| c.material[o]).collect();
        c.group = order.iter().map(|&o| c.group[o]).collect();
        c.id = order.iter().map(|&o| c.id[o]).collect();
    }

    /// Position column bytes, for zero-copy export (`bytemuck`).
    pub fn column_bytes(col: &[f64]) -> &[u8] {
        bytemuck::cast_slice(col)
    }

    pub fn kinetic_energy(&self) -> f64 {
        let (h, c) = (&self.hot, &self.cold);
        let mut e = 0.0;
        for i in 0..self.len() {
            let v = h.vel.get(i);
            let w = h.omega.get(i);
            e += 0.5 * c.mass[i] * dot(v, v) + 0.5 * c.inertia[i] * dot(w, w);
        }
        e
    }
}

/// Stores at least this large permute their columns in parallel.
const PERMUTE_PARALLEL_MIN: usize = 16384;

#[cfg(test)]
mod tests {
    use super::*;

    fn init(r: f64) -> ParticleInit {
        ParticleInit {
            pos: [r, 2.0 * r, 3.0 * r],
            vel: [0.0; 3],
            omega: [0.0; 3],
            radius: r,
            density: 1000.0,
            kind: Kind::Free,
            material: 0,
            group: 0,
        }
    }

    #[test]
    fn permute_moves_every_column_and_keeps_ids() {
        let mut p = Particles::new();
        for k in 1..=4 {
            p.push(init(k as f64));
        }
        p.permute(&[2, 0, 3, 1]);
        assert_eq!(p.cold.id, vec![2, 0, 3, 1]);
        assert_eq!(p.cold.radius, vec![3.0, 1.0, 4.0, 2.0]);
        assert_eq!(p.hot.pos.y, vec![6.0, 2.0, 8.0, 4.0]);
    }

    #[test]
    fn sphere_mass_and_inertia() {
        let mut p = Particles::new();
        p.push(init(0.5));
        let m = 1000.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.125;
        assert!((p.cold.mass[0] - m).abs() < 1e-12 * m);
        assert!((p.cold.inertia[0] - 0.4 * m * 0.25).abs() < 1e-12 * m);
    }
}
