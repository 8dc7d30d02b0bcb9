//! Verlet neighbour list over a cell grid whose cells are visited in Morton order.
//!
//! Cells are at least one interaction range (largest diameter + skin) wide; a particle's
//! candidates are in its own and the 26 adjacent cells (periodic images folded in, each
//! cell once). The list is a half list: pair (i, j) with i < j in the current particle
//! order, stored as two index columns so a SIMD kernel can gather from them. It is rebuilt
//! only when some particle has moved more than half the skin since the last build.
//!
//! [`morton_order`] gives the permutation that sorts particles by the Morton code of their
//! cell; applying it at each rebuild keeps neighbours close in memory.
//!
//! Files: [`grid`] (cells and the Morton order), [`within`] (the one distance test, over
//! `Real`), `build` (the list), `rebuild` (when to rebuild).

mod build;
pub mod grid;
pub mod morton;
mod rebuild;
pub mod within;

pub use grid::morton_order;
pub use rebuild::HorizontalFlow;

use crate::engine::store::Vec3Cols;

/// Half neighbour list with a Verlet skin.
#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    pub skin: f64,
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    ref_pos: Vec3Cols,
    pub builds: u64,
    /// Largest radius at the last build.
    rmax: f64,
}

impl NeighborList {
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Default::default()
        }
    }

    pub fn len(&self) -> usize {
        self.i.len()
    }

    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Drop the pairs with a particle at index `n` or above (particles cut off the end of
    /// the store); the others keep their order. Returns each old pair's new index
    /// (`u32::MAX` for a dropped pair).
    pub fn retain_below(&mut self, n: usize) -> Vec<u32> {
        let n = n as u32;
        let mut map = vec![u32::MAX; self.len()];
        let mut kept = 0;
        for (k, to) in map.iter_mut().enumerate() {
            let (i, j) = (self.i[k], self.j[k]);
            if i < n && j < n {
                self.i[kept] = i;
                self.j[kept] = j;
                *to = kept as u32;
                kept += 1;
            }
        }
        self.i.truncate(kept);
        self.j.truncate(kept);
        for col in self.ref_pos.cols_vec_mut() {
            col.truncate((n as usize).min(col.len()));
        }
        map
    }

    /// Follow a reorder of the particles (new index k holds old `order[k]`): pair indices
    /// and reference positions are relabelled, so the list and any data aligned with its
    /// pairs stay valid without a rebuild.
    pub fn relabel(&mut self, order: &[usize]) {
        let mut inv = vec![0u32; order.len()];
        for (k, &o) in order.iter().enumerate() {
            inv[o] = k as u32;
        }
        for idx in self.i.iter_mut().chain(self.j.iter_mut()) {
            *idx = inv[*idx as usize];
        }
        if self.ref_pos.len() == order.len() {
            let old = self.ref_pos.clone();
            for (k, &o) in order.iter().enumerate() {
                self.ref_pos.set(k, old.get(o));
            }
        }
    }
}
