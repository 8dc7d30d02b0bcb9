//! The cell grid the neighbour search bins particles into, and the Morton order of its
//! cells.

use rayon::prelude::*;

use super::morton;
use crate::engine::domain::Domain;
use crate::engine::store::Vec3Cols;
use crate::error::{Error, Result};

/// Particles per task of the parallel passes over particles.
pub(super) const BUILD_CHUNK: usize = 2048;

/// Cell grid over the particles: cells at least one interaction range wide.
#[derive(Clone, Debug)]
pub(super) struct Grid {
    pub origin: [f64; 3],
    pub width: [f64; 3],
    pub n: [usize; 3],
}

impl Grid {
    pub fn new(pos: &Vec3Cols, domain: &Domain, range: f64) -> Result<Self> {
        let mut origin = [0.0; 3];
        let mut width = [0.0; 3];
        let mut n = [1usize; 3];
        for k in 0..3 {
            let col = pos.cols()[k];
            if domain.periodic[k] {
                let l = domain.length(k);
                // Minimum image needs every interacting pair to have one image in range.
                if l < 2.0 * range {
                    return Err(Error::Config(format!(
                        "periodic length {l:.4e} m along axis {k} is shorter than twice the \
                         interaction range {range:.4e} m (largest diameter + skin)"
                    )));
                }
                n[k] = ((l / range).floor() as usize).max(1);
                width[k] = l / n[k] as f64;
                origin[k] = domain.lo[k];
            } else {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for &x in col {
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
                if col.is_empty() {
                    lo = 0.0;
                    hi = 0.0;
                }
                n[k] = (((hi - lo) / range).floor() as usize + 1).min(1 << 20);
                width[k] = range.max((hi - lo) / n[k] as f64 * (1.0 + 1e-12));
                origin[k] = lo;
            }
        }
        Ok(Self { origin, width, n })
    }

    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    #[inline]
    pub fn coord(&self, k: usize, x: f64, domain: &Domain) -> usize {
        let x = domain.wrap_coord(k, x);
        let c = ((x - self.origin[k]) / self.width[k]).floor();
        (c.max(0.0) as usize).min(self.n[k] - 1)
    }

    pub fn cell_of(&self, p: [f64; 3], domain: &Domain) -> [usize; 3] {
        [
            self.coord(0, p[0], domain),
            self.coord(1, p[1], domain),
            self.coord(2, p[2], domain),
        ]
    }

    pub fn linear(&self, c: [usize; 3]) -> usize {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    /// The cell coordinates of linear index `c`.
    pub fn coords(&self, c: usize) -> [usize; 3] {
        [
            c % self.n[0],
            (c / self.n[0]) % self.n[1],
            c / (self.n[0] * self.n[1]),
        ]
    }

    /// Distinct neighbouring cells of `c` (itself included), periodic wrap applied.
    pub fn stencil(&self, c: [usize; 3], domain: &Domain, out: &mut Vec<usize>) {
        out.clear();
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let mut cc = [0usize; 3];
                    let mut ok = true;
                    for (k, d) in [dx, dy, dz].into_iter().enumerate() {
                        let v = c[k] as i64 + d;
                        let nk = self.n[k] as i64;
                        if domain.periodic[k] {
                            cc[k] = v.rem_euclid(nk) as usize;
                        } else if v < 0 || v >= nk {
                            ok = false;
                        } else {
                            cc[k] = v as usize;
                        }
                    }
                    if ok {
                        out.push(self.linear(cc));
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// The interaction range of the list: the largest diameter plus the skin.
pub(super) fn interaction_range(radius: &[f64], skin: f64) -> f64 {
    2.0 * radius.iter().cloned().fold(0.0, f64::max) + skin
}

/// The permutation that sorts particles into row order: by row of cells (the cells of one
/// (y, z)), rows in the Morton order of (y, z), then by the cell's x, then by index. Rows
/// close in the Morton order are close in space, and the cells of a row are consecutive,
/// so a particle's neighbour cells are a few runs of consecutive particles (the build
/// loads them into lanes directly).
pub fn morton_order(
    pos: &Vec3Cols,
    radius: &[f64],
    domain: &Domain,
    skin: f64,
) -> Result<Vec<usize>> {
    let range = interaction_range(radius, skin);
    let grid = Grid::new(pos, domain, range)?;
    let key = |i: usize| {
        let c = grid.cell_of(pos.get(i), domain);
        (morton::encode(c[1] as u32, c[2] as u32, 0), c[0], i)
    };
    // The keys are distinct (index tie-break), so any sort gives the one order.
    let mut keys: Vec<(u64, usize, usize)>;
    if pos.len() >= BUILD_CHUNK * 4 {
        keys = (0..pos.len()).into_par_iter().map(key).collect();
        keys.par_sort_unstable();
    } else {
        keys = (0..pos.len()).map(key).collect();
        keys.sort_unstable();
    }
    Ok(keys.into_iter().map(|(_, _, i)| i).collect())
}
