//! Per-contact history: the stored elastic shear force of paper Eq. 1b and the shear
//! stiffness it was stored with (needed to book the energy the incremental Mindlin law
//! creates or destroys when ks changes with the overlap).
//!
//! The pairs' history is compact ([`PairHistory`]): only the pairs that touched in the
//! last force pass have one, stored in pair order, so a step reads and writes it in
//! sequence instead of touching a column as long as the whole neighbour list.

use crate::engine::contact::hertz_mindlin::ShearState;
use crate::engine::neighbor::NeighborList;
use crate::engine::store::Vec3Cols;

/// History columns aligned with a list of contacts (neighbour pairs, or particles for a
/// wall). `damping` (the dashpot forces the ledger keeps, see [`ShearState::damping`]) is
/// either empty, meaning zero everywhere (the ledger off: nothing is stored or copied), or
/// as long as `ks`; the first nonzero entry set or pushed fills it in.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HistoryCols {
    pub shear: Vec3Cols,
    pub ks: Vec<f64>,
    pub damping: Vec3Cols,
}

impl HistoryCols {
    pub fn zeros(n: usize) -> Self {
        Self {
            shear: Vec3Cols::zeros(n),
            ks: vec![0.0; n],
            damping: Vec3Cols::default(),
        }
    }

    pub fn len(&self) -> usize {
        self.ks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ks.is_empty()
    }

    /// Whether the dashpot forces are stored (else they are all zero).
    #[inline]
    pub fn has_damping(&self) -> bool {
        !self.damping.is_empty()
    }

    /// Store the dashpot forces from now on (zero where none was stored).
    pub fn keep_damping(&mut self) {
        if !self.has_damping() {
            self.damping = Vec3Cols::zeros(self.len());
        }
    }

    #[inline]
    pub fn get(&self, k: usize) -> ShearState {
        ShearState {
            shear: self.shear.get(k),
            ks: self.ks[k],
            damping: if self.has_damping() {
                self.damping.get(k)
            } else {
                [0.0; 3]
            },
        }
    }

    #[inline]
    pub fn set(&mut self, k: usize, s: ShearState) {
        self.shear.set(k, s.shear);
        self.ks[k] = s.ks;
        if self.has_damping() || s.damping != [0.0; 3] {
            self.keep_damping();
            self.damping.set(k, s.damping);
        }
    }

    pub fn push(&mut self, s: ShearState) {
        if self.has_damping() || s.damping != [0.0; 3] {
            self.keep_damping();
            self.damping.push(s.damping);
        }
        self.shear.push(s.shear);
        self.ks.push(s.ks);
    }

    /// Keep the first `n` entries.
    pub fn truncate(&mut self, n: usize) {
        for col in self.shear.cols_vec_mut() {
            col.truncate(n);
        }
        self.ks.truncate(n);
        if self.has_damping() {
            for col in self.damping.cols_vec_mut() {
                col.truncate(n);
            }
        }
    }

    /// Grow (with zero entries) or cut to `n` entries.
    pub fn resize(&mut self, n: usize) {
        for col in self.shear.cols_vec_mut() {
            col.resize(n, 0.0);
        }
        self.ks.resize(n, 0.0);
        if self.has_damping() {
            for col in self.damping.cols_vec_mut() {
                col.resize(n, 0.0);
            }
        }
    }

    /// New index k takes old entry `order[k]`.
    pub fn permute(&mut self, order: &[usize]) {
        let old = self.clone();
        for (k, &o) in order.iter().enumerate() {
            self.set(k, old.get(o));
        }
    }
}

/// The contact history of the neighbour pairs: `states[c]` belongs to pair `pairs[c]`
/// (indices into the list, ascending; the shear force on the pair's `i`), followed by one
/// zero entry that pairs without history point at. Pairs not listed have none.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct PairHistory {
    pub pairs: Vec<u32>,
    pub states: HistoryCols,
}

/// Histories kept across a rebuild, by particle pair: the pairs whose lower particle
/// index is `lo` are `bucket[start[lo]..start[lo + 1]]`, as (higher index, state as the
/// shear force on `lo`).
#[derive(Clone, Debug, Default)]
pub struct SavedHistory {
    start: Vec<u32>,
    bucket: Vec<(u32, ShearState)>,
}

impl PairHistory {
    /// Follow a list that lost pairs: `map[k]` is old pair k's new index (`u32::MAX`:
    /// gone); the kept pairs stay in order (see `NeighborList::retain_below`).
    pub fn remap_pairs(&mut self, map: &[u32]) {
        if self.pairs.is_empty() {
            return;
        }
        let old = std::mem::take(self);
        for (c, &k) in old.pairs.iter().enumerate() {
            let to = map[k as usize];
            if to != u32::MAX {
                self.pairs.push(to);
                self.states.push(old.states.get(c));
            }
        }
        self.states.push(ShearState::default());
    }

    /// The state of pair `k` (zero if it has none).
    pub fn get(&self, k: u32) -> ShearState {
        match self.pairs.binary_search(&k) {
            Ok(c) => self.states.get(c),
            Err(_) => ShearState::default(),
        }
    }

    /// For each pair of `touching` (ascending), the index of its state in `states`: a
    /// merge of the two ascending lists.
    pub fn sources(&self, touching: &[u32], out: &mut Vec<u32>) {
        let prev = &self.pairs;
        let none = prev.len() as u32;
        let mut p = 0;
        out.extend(touching.iter().map(|&k| {
            while p < prev.len() && prev[p] < k {
                p += 1;
            }
            if p < prev.len() && prev[p] == k {
                p as u32
            } else {
                none
            }
        }));
    }

    /// The nonzero histories by particle pair, from the list `nl` they are aligned with
    /// (relabelled to the current particle order), for [`Self::restore`] after a rebuild.
    pub fn save(&self, nl: &NeighborList, particles: usize) -> SavedHistory {
        let mut keyed: Vec<(u32, u32, ShearState)> = Vec::with_capacity(self.pairs.len());
        for (c, &k) in self.pairs.iter().enumerate() {
            let mut s = self.states.get(c);
            if s == ShearState::default() {
                continue;
            }
            let (i, j) = (nl.i[k as usize], nl.j[k as usize]);
            if i > j {
                s = s.flipped();
            }
            keyed.push((i.min(j), i.max(j), s));
        }
        let mut start = vec![0u32; particles + 1];
        for &(lo, _, _) in &keyed {
            start[lo as usize + 1] += 1;
        }
        for i in 0..particles {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut bucket = vec![(0u32, ShearState::default()); keyed.len()];
        for &(lo, hi, s) in &keyed {
            bucket[fill[lo as usize] as usize] = (hi, s);
            fill[lo as usize] += 1;
        }
        SavedHistory { start, bucket }
    }

    /// Give the pairs of the new list `nl` the saved histories: they become the pairs
    /// "touched in the last pass", in pair order.
    pub fn restore(&mut self, nl: &NeighborList, saved: &SavedHistory) {
        let SavedHistory { start, bucket } = saved;
        self.pairs.clear();
        self.states = HistoryCols::default();
        if !bucket.is_empty() {
            for k in 0..nl.len() {
                let (i, j) = (nl.i[k], nl.j[k]);
                let (lo, hi) = (i.min(j), i.max(j));
                let (b0, b1) = (start[lo as usize] as usize, start[lo as usize + 1] as usize);
                if let Some(&(_, s)) = bucket[b0..b1].iter().find(|e| e.0 == hi) {
                    let mut s = s;
                    if i > j {
                        s = s.flipped();
                    }
                    self.states.push(s);
                    self.pairs.push(k as u32);
                }
            }
        }
        self.states.push(ShearState::default());
    }
}
