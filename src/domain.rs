//! The simulation box: periodic or open along each axis.

use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
    pub periodic: [bool; 3],
}

impl Domain {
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
        Ok(Self { lo, hi, periodic })
    }

    /// An open box (no periodic axis), e.g. an isolated cluster.
    pub fn open() -> Self {
        Self {
            lo: [0.0; 3],
            hi: [0.0; 3],
            periodic: [false; 3],
        }
    }

    #[inline]
    pub fn length(&self, k: usize) -> f64 {
        self.hi[k] - self.lo[k]
    }

    /// Minimum-image separation vector.
    #[inline]
    pub fn min_image(&self, mut d: [f64; 3]) -> [f64; 3] {
        for (k, dk) in d.iter_mut().enumerate() {
            if self.periodic[k] {
                let l = self.length(k);
                *dk -= l * (*dk / l).round();
            }
        }
        d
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
