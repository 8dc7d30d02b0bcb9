//! Per-contact history: the stored elastic shear force of paper Eq. 1b and the shear
//! stiffness it was stored with (needed to book the energy the incremental Mindlin law
//! creates or destroys when ks changes with the overlap).

use crate::real::Real;
use crate::store::Vec3Cols;

/// History of one contact (or of a lane of contacts). `ks == 0` means "no contact last
/// step".
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShearState<R: Real = f64> {
    pub shear: [R; 3],
    pub ks: R,
}

/// History columns aligned with a list of contacts (neighbour pairs, or particles for a
/// wall).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HistoryCols {
    pub shear: Vec3Cols,
    pub ks: Vec<f64>,
}

impl HistoryCols {
    pub fn zeros(n: usize) -> Self {
        Self {
            shear: Vec3Cols::zeros(n),
            ks: vec![0.0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.ks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ks.is_empty()
    }

    #[inline]
    pub fn get(&self, k: usize) -> ShearState {
        ShearState {
            shear: self.shear.get(k),
            ks: self.ks[k],
        }
    }

    #[inline]
    pub fn set(&mut self, k: usize, s: ShearState) {
        self.shear.set(k, s.shear);
        self.ks[k] = s.ks;
    }

    pub fn push(&mut self, s: ShearState) {
        self.shear.push(s.shear);
        self.ks.push(s.ks);
    }

    /// New index k takes old entry `order[k]`.
    pub fn permute(&mut self, order: &[usize]) {
        let old = self.clone();
        for (k, &o) in order.iter().enumerate() {
            self.set(k, old.get(o));
        }
    }
}
