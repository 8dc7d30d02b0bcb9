//! The simulation box: periodic or open along each axis.

use crate::engine::real::{Real, V3};
use crate::error::{Error, Result};

/// The simulation box: bounds per axis, each periodic or open.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Domain {
    /// Lower corner (m).
    pub lo: [f64; 3],
    /// Upper corner (m); for an open axis not a bound.
    pub hi: [f64; 3],
    /// Which axes are periodic.
    pub periodic: [bool; 3],
    /// hi − lo and its inverse on periodic axes (0 on open ones), precomputed: the
    /// minimum image runs for every candidate pair every step.
    len: [f64; 3],
    inv_len: [f64; 3],
}

impl Domain {
    /// A box from `lo` to `hi`, periodic along the axes `periodic` marks (a periodic axis needs hi > lo).
    pub fn new(lo: [f64; 3], hi: [f64; 3], periodic: [bool; 3]) -> Result<Self> {
        for k in 0..3 {
            let len = hi[k] - lo[k];
            if periodic[k] && !(len.is_finite() && len > 0.0) {
                return Err(Error::invalid(
                    format!("domain length along axis {k}"),
                    len,
                    "a finite length > 0 on a periodic axis",
                ));
            }
        }
        let mut len = [0.0; 3];
        let mut inv_len = [0.0; 3];
        for k in 0..3 {
            if periodic[k] {
                len[k] = hi[k] - lo[k];
                inv_len[k] = 1.0 / len[k];
            }
        }
        Ok(Self {
            lo,
            hi,
            periodic,
            len,
            inv_len,
        })
    }

    /// An open box (no periodic axis), e.g. an isolated cluster.
    pub fn open() -> Self {
        Self {
            lo: [0.0; 3],
            hi: [0.0; 3],
            periodic: [false; 3],
            len: [0.0; 3],
            inv_len: [0.0; 3],
        }
    }

    #[inline]
    /// Length of axis `k` (m).
    pub fn length(&self, k: usize) -> f64 {
        self.hi[k] - self.lo[k]
    }

    /// Minimum-image separation vector, of one pair or of a lane of pairs: the one
    /// definition every kernel, the neighbour search and the measurements use. Branch
    /// free: on an open axis len = inv_len = 0 and the correction vanishes.
    #[inline(always)]
    pub fn min_image<R: Real>(&self, d: V3<R>) -> V3<R> {
        let (l, inv) = (self.len, self.inv_len);
        [
            d[0] - R::splat(l[0]) * (d[0] * R::splat(inv[0])).round(),
            d[1] - R::splat(l[1]) * (d[1] * R::splat(inv[1])).round(),
            d[2] - R::splat(l[2]) * (d[2] * R::splat(inv[2])).round(),
        ]
    }

    /// Map a coordinate into [lo, hi) along the periodic axes.
    #[inline]
    pub fn wrap_coord(&self, k: usize, x: f64) -> f64 {
        if self.periodic[k] {
            let l = self.length(k);
            let mut w = x - l * ((x - self.lo[k]) / l).floor();
            if w >= self.hi[k] {
                w -= l;
            }
            w
        } else {
            x
        }
    }
}
