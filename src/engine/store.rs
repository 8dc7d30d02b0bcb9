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

/// Three columns, one per Cartesian component, of equal length.
///
/// Read through [`Particles`] as slices: `x()`, `y()`, `z()`, or as bytes.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Vec3Cols {
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) z: Vec<f64>,
}

impl Vec3Cols {
    /// Overwrite every vector with `other`'s, in place (the columns keep their addresses).
    pub(crate) fn copy_from(&mut self, other: &Vec3Cols) {
        self.x.copy_from_slice(&other.x);
        self.y.copy_from_slice(&other.y);
        self.z.copy_from_slice(&other.z);
    }

    /// `n` zero vectors.
    pub fn zeros(n: usize) -> Self {
        Self {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
        }
    }

    /// Entries per column.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// No entries.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The x column.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The y column.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The z column.
    pub fn z(&self) -> &[f64] {
        &self.z
    }

    /// Entry `i` as a vector.
    #[inline]
    pub fn get(&self, i: usize) -> [f64; 3] {
        [self.x[i], self.y[i], self.z[i]]
    }

    /// Set entry `i`.
    #[inline]
    pub fn set(&mut self, i: usize, v: [f64; 3]) {
        self.x[i] = v[0];
        self.y[i] = v[1];
        self.z[i] = v[2];
    }

    /// Add `v` to entry `i`.
    #[inline]
    pub fn add(&mut self, i: usize, v: [f64; 3]) {
        self.x[i] += v[0];
        self.y[i] += v[1];
        self.z[i] += v[2];
    }

    /// Append an entry.
    pub fn push(&mut self, v: [f64; 3]) {
        self.x.push(v[0]);
        self.y.push(v[1]);
        self.z.push(v[2]);
    }

    /// Set every component of every entry to `v`.
    pub fn fill(&mut self, v: f64) {
        self.x.fill(v);
        self.y.fill(v);
        self.z.fill(v);
    }

    /// The three column vectors, to resize together.
    pub(crate) fn cols_vec_mut(&mut self) -> [&mut Vec<f64>; 3] {
        [&mut self.x, &mut self.y, &mut self.z]
    }

    /// The three columns as mutable slices at once.
    pub fn cols_mut(&mut self) -> [&mut [f64]; 3] {
        [&mut self.x, &mut self.y, &mut self.z]
    }

    /// The three columns as slices at once.
    pub fn cols(&self) -> [&[f64]; 3] {
        [&self.x, &self.y, &self.z]
    }
}

/// How a particle moves.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    bytemuck::NoUninit,
    serde::Serialize,
    serde::Deserialize,
)]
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
    /// Position (m).
    pub pos: Vec3Cols,
    /// Velocity (m/s).
    pub vel: Vec3Cols,
    /// Angular velocity (rad/s).
    pub omega: Vec3Cols,
    /// Velocity and spin predicted at the end of the step, v(t+dt/2) + F(t) dt/(2m), for
    /// the velocity-dependent forces (the integrator writes them).
    pub vel_pred: Vec3Cols,
    /// Angular velocity predicted like `vel_pred`.
    pub omega_pred: Vec3Cols,
    /// Force of the last force pass (N).
    pub force: Vec3Cols,
    /// Torque of the last force pass (N m).
    pub torque: Vec3Cols,
}

impl Hot {
    /// Every hot column, each a particle-length `Vec3Cols`: what a reorder, an edit or a
    /// truncation must move together.
    pub(crate) fn columns_mut(&mut self) -> [&mut Vec3Cols; 7] {
        [
            &mut self.pos,
            &mut self.vel,
            &mut self.omega,
            &mut self.vel_pred,
            &mut self.omega_pred,
            &mut self.force,
            &mut self.torque,
        ]
    }
}

/// Per-particle data that changes rarely.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cold {
    /// Radius (m).
    pub radius: Vec<f64>,
    /// Mass (kg).
    pub mass: Vec<f64>,
    /// 1 / mass for free particles, 0 for kinematic ones.
    pub inv_mass: Vec<f64>,
    /// Moment of inertia of a solid sphere, (2/5) m r².
    pub inertia: Vec<f64>,
    /// 1 / inertia for free particles, 0 for kinematic ones.
    pub inv_inertia: Vec<f64>,
    /// How each particle moves.
    pub kind: Vec<Kind>,
    /// Index into the simulation's material table.
    pub material: Vec<u16>,
    /// Group label (e.g. 0 flow, 1 bottom platform, 2 top platform), set by the scene.
    pub group: Vec<u16>,
    /// Stable identity: survives reorders, used for contact history and output.
    pub id: Vec<u32>,
}

/// The particle store. Indices are positions in the current order (a simulation
/// reorders its particles at each neighbour rebuild); [`Particles::ids`] are stable.
///
/// Every column is a slice (`&[f64]`, one per component), borrowed without a copy;
/// [`Particles::column_bytes`] views one as bytes.
///
/// ```
/// use bagnold::{Kind, ParticleInit, Particles};
///
/// let mut p = Particles::new();
/// p.push(ParticleInit {
///     pos: [0.0, 0.0, 0.1],
///     vel: [1.0, 0.0, 0.0],
///     omega: [0.0; 3],
///     radius: 0.005,
///     density: 1050.0,
///     kind: Kind::Free,
///     material: 0,
///     group: 0,
/// });
/// assert_eq!(p.velocities().x(), &[1.0]);
/// assert_eq!(Particles::column_bytes(p.radii()).len(), 8);
/// ```
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    pub(crate) hot: Hot,
    pub(crate) cold: Cold,
}

/// What is needed to add one particle.
#[derive(Clone, Copy, Debug)]
pub struct ParticleInit {
    /// Position (m).
    pub pos: [f64; 3],
    /// Velocity (m/s).
    pub vel: [f64; 3],
    /// Angular velocity (rad/s).
    pub omega: [f64; 3],
    /// Radius (m).
    pub radius: f64,
    /// Density (kg/m³); with the radius it gives the mass of a solid sphere.
    pub density: f64,
    /// Free (integrated) or kinematic (moved at its velocity).
    pub kind: Kind,
    /// Index into the simulation's material table.
    pub material: u16,
    /// A label the scene gives (the shear cell's: [`crate::group`]).
    pub group: u16,
}

impl Particles {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.cold.radius.len()
    }

    /// No particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Positions (m).
    pub fn positions(&self) -> &Vec3Cols {
        &self.hot.pos
    }

    /// Velocities (m/s).
    pub fn velocities(&self) -> &Vec3Cols {
        &self.hot.vel
    }

    /// Angular velocities (rad/s).
    pub fn angular_velocities(&self) -> &Vec3Cols {
        &self.hot.omega
    }

    /// Forces of the last force pass (N).
    pub fn forces(&self) -> &Vec3Cols {
        &self.hot.force
    }

    /// Torques of the last force pass (N m).
    pub fn torques(&self) -> &Vec3Cols {
        &self.hot.torque
    }

    /// Radii (m).
    pub fn radii(&self) -> &[f64] {
        &self.cold.radius
    }

    /// Masses (kg).
    pub fn masses(&self) -> &[f64] {
        &self.cold.mass
    }

    /// Moments of inertia (kg m²).
    pub fn inertias(&self) -> &[f64] {
        &self.cold.inertia
    }

    /// How each particle moves.
    pub fn kinds(&self) -> &[Kind] {
        &self.cold.kind
    }

    /// The kinds as bytes (0 free, 1 kinematic), without a copy.
    pub fn kinds_u8(&self) -> &[u8] {
        bytemuck::cast_slice(&self.cold.kind)
    }

    /// Material indices.
    pub fn material_indices(&self) -> &[u16] {
        &self.cold.material
    }

    /// Group labels (the shear cell's: [`crate::group`]).
    pub fn groups(&self) -> &[u16] {
        &self.cold.group
    }

    /// Stable ids: they survive reorders and removals.
    pub fn ids(&self) -> &[u32] {
        &self.cold.id
    }

    /// The per-particle data the step touches every step (internal; for tests).
    #[doc(hidden)]
    pub fn hot(&self) -> &Hot {
        &self.hot
    }

    /// The hot columns, mutable (internal; for tests of the passes on a bare store).
    #[doc(hidden)]
    pub fn hot_mut(&mut self) -> &mut Hot {
        &mut self.hot
    }

    /// The per-particle data that changes rarely (internal; for tests).
    #[doc(hidden)]
    pub fn cold(&self) -> &Cold {
        &self.cold
    }

    /// The rarely changing columns, mutable (internal; for tests that mark particles
    /// kinematic on a bare store).
    #[doc(hidden)]
    pub fn cold_mut(&mut self) -> &mut Cold {
        &mut self.cold
    }

    /// Keep the first `n` particles.
    pub(crate) fn truncate(&mut self, n: usize) {
        for v in self.hot.columns_mut() {
            for col in v.cols_vec_mut() {
                col.truncate(n);
            }
        }
        let c = &mut self.cold;
        for col in [
            &mut c.radius,
            &mut c.mass,
            &mut c.inv_mass,
            &mut c.inertia,
            &mut c.inv_inertia,
        ] {
            col.truncate(n);
        }
        c.kind.truncate(n);
        c.material.truncate(n);
        c.group.truncate(n);
        c.id.truncate(n);
    }

    /// Append a particle; its id is its index at insertion (a store built by pushes has
    /// ids `0..len`). Returns its index.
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
        self.permute_in(order, false, true);
    }

    /// [`Particles::permute`]; `pinned` keeps every column at its address (the reordered
    /// values copied back instead of the buffers swapped: one copy more per column), for
    /// views a foreign runtime holds across steps. The values are the same either way.
    /// Without `forces` the force and torque columns stay as they are, in the old order:
    /// for a reorder the next force pass follows, which overwrites them.
    pub(crate) fn permute_in(&mut self, order: &[usize], pinned: bool, forces: bool) {
        assert_eq!(order.len(), self.len(), "permutation length");
        let c = &mut self.cold;
        let mut cols: Vec<&mut Vec<f64>> = Vec::with_capacity(26);
        // Every field by name: a column added to `Hot` must be placed here.
        let Hot {
            pos,
            vel,
            omega,
            vel_pred,
            omega_pred,
            force,
            torque,
        } = &mut self.hot;
        let mut moved = vec![pos, vel, omega, vel_pred, omega_pred];
        if forces {
            moved.extend([force, torque]);
        }
        for v in moved {
            cols.extend(v.cols_vec_mut());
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
            if pinned {
                col.copy_from_slice(scratch);
            } else {
                std::mem::swap(*col, scratch);
            }
        };
        if order.len() >= PERMUTE_PARALLEL_MIN {
            use rayon::prelude::*;
            cols.par_iter_mut().for_each_init(Vec::new, permuted);
        } else {
            let mut scratch = Vec::new();
            cols.iter_mut().for_each(|c| permuted(&mut scratch, c));
        }
        fn reorder<T: Copy>(col: &mut Vec<T>, order: &[usize], pinned: bool) {
            let new: Vec<T> = order.iter().map(|&o| col[o]).collect();
            if pinned {
                col.copy_from_slice(&new);
            } else {
                *col = new;
            }
        }
        reorder(&mut c.kind, order, pinned);
        reorder(&mut c.material, order, pinned);
        reorder(&mut c.group, order, pinned);
        reorder(&mut c.id, order, pinned);
    }

    /// A column's bytes, for zero-copy export (`bytemuck`): native-endian `f64`s.
    pub fn column_bytes(col: &[f64]) -> &[u8] {
        bytemuck::cast_slice(col)
    }

    /// Kinetic energy, translation and rotation, of every particle (J).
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
