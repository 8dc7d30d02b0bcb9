//! The cell grid the neighbour search bins particles into, and the Morton order of its
//! cells.

use rayon::prelude::*;

use super::morton;
use crate::engine::domain::Domain;
use crate::engine::real::{Real, SimdReal, LANES};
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
                let (mut lo, mut hi) = min_max(col);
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

    /// [`Self::coord`] of a lane of coordinates, the same arithmetic lane by lane (IEEE
    /// division and rounding are exact per lane; the floor from `round`, exact for every
    /// finite value), the cell index as an integer-valued lane.
    #[inline(always)]
    fn coord_lanes(&self, k: usize, x: SimdReal, domain: &Domain) -> SimdReal {
        let s = SimdReal::splat;
        let floor = |t: SimdReal| {
            let r = t.round();
            r - SimdReal::select(r.gt(t), s(1.0), s(0.0))
        };
        let x = if domain.periodic[k] {
            let l = domain.length(k);
            let w = x - s(l) * floor((x - s(domain.lo[k])) / s(l));
            SimdReal::select(w.lt(s(domain.hi[k])), w, w - s(l))
        } else {
            x
        };
        let c = floor((x - s(self.origin[k])) / s(self.width[k]));
        c.max(s(0.0)).min(s((self.n[k] - 1) as f64))
    }

    /// [`Self::cell_of`] of every particle, in blocks of [`LANES`] (the divisions of a
    /// block run side by side), in parallel chunks with `par`: the same cells on every
    /// path.
    pub fn cells_of(&self, pos: &Vec3Cols, domain: &Domain, par: bool) -> Vec<[u32; 3]> {
        let range = |a: usize, out: &mut [[u32; 3]]| {
            let b = a + out.len();
            let full = a + (b - a) / LANES * LANES;
            for i in (a..full).step_by(LANES) {
                for (k, col) in pos.cols().into_iter().enumerate() {
                    let c = self.coord_lanes(k, SimdReal::load(col, i), domain);
                    for l in 0..LANES {
                        out[i - a + l][k] = c.lane(l) as u32;
                    }
                }
            }
            for i in full..b {
                out[i - a] = self.cell_of(pos.get(i), domain).map(|c| c as u32);
            }
        };
        let mut out = vec![[0u32; 3]; pos.len()];
        if par {
            out.par_chunks_mut(BUILD_CHUNK)
                .enumerate()
                .for_each(|(t, part)| range(t * BUILD_CHUNK, part));
        } else {
            range(0, &mut out);
        }
        out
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

/// The interaction range of the list: the largest diameter (radius `rmax`) plus the skin.
pub(super) fn interaction_range(rmax: f64, skin: f64) -> f64 {
    2.0 * rmax + skin
}

/// The largest radius (0 for none).
pub(super) fn largest_radius(radius: &[f64]) -> f64 {
    min_max(radius).1.max(0.0)
}

/// The smallest and largest value of `xs` (±∞ reversed when empty; NaN ignored, as by
/// `f64::min` and `f64::max`), over 8 lanes: a minimum and a maximum are the same in any
/// order, and the lanes run side by side instead of as one chain of dependent steps.
pub(super) fn min_max(xs: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = ([f64::INFINITY; 8], [f64::NEG_INFINITY; 8]);
    let blocks = xs.chunks_exact(8);
    let rest = blocks.remainder();
    for b in blocks {
        for l in 0..8 {
            lo[l] = lo[l].min(b[l]);
            hi[l] = hi[l].max(b[l]);
        }
    }
    let lo = lo.iter().chain(rest).fold(f64::INFINITY, |a, &x| a.min(x));
    let hi = hi
        .iter()
        .chain(rest)
        .fold(f64::NEG_INFINITY, |a, &x| a.max(x));
    (lo, hi)
}

/// The permutation that sorts particles into row order: by row of cells (the cells of one
/// (y, z)), rows in the Morton order of (y, z), then by the cell's x, then by index. Rows
/// close in the Morton order are close in space, and the cells of a row are consecutive,
/// so a particle's neighbour cells are a few runs of consecutive particles (the build
/// loads them into lanes directly).
///
/// A counting sort over the cells ranked in that order (stable, so ties keep the index
/// order): O(particles + cells), the same permutation as sorting the keys
/// (Morton code of (y, z), x, index).
pub fn morton_order(
    pos: &Vec3Cols,
    radius: &[f64],
    domain: &Domain,
    skin: f64,
) -> Result<Vec<usize>> {
    let range = interaction_range(largest_radius(radius), skin);
    let grid = Grid::new(pos, domain, range)?;
    let (nx, ny, nz) = (grid.n[0], grid.n[1], grid.n[2]);
    // Rank of each row (y + ny z) in the Morton order of (y, z): the codes are distinct.
    let mut rows: Vec<(u64, usize)> = (0..ny * nz)
        .map(|r| (morton::encode((r % ny) as u32, (r / ny) as u32, 0), r))
        .collect();
    rows.sort_unstable();
    let mut row_rank = vec![0usize; ny * nz];
    for (k, &(_, r)) in rows.iter().enumerate() {
        row_rank[r] = k;
    }
    let n = pos.len();
    let par = n >= BUILD_CHUNK * 4;
    let cells = grid.cells_of(pos, domain, par);
    let rank = |c: &[u32; 3]| {
        let c = c.map(|c| c as usize);
        row_rank[c[1] + ny * c[2]] * nx + c[0]
    };
    let ranks: Vec<usize> = if par {
        cells.par_iter().map(rank).collect()
    } else {
        cells.iter().map(rank).collect()
    };
    let mut start = vec![0usize; grid.cells() + 1];
    for &r in &ranks {
        start[r + 1] += 1;
    }
    for c in 0..grid.cells() {
        start[c + 1] += start[c];
    }
    let mut order = vec![0usize; n];
    for (i, &r) in ranks.iter().enumerate() {
        order[start[r]] = i;
        start[r] += 1;
    }
    Ok(order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::rng::Rng;

    /// The cells in lanes are `cell_of`'s, particle for particle, serially and in
    /// parallel chunks: random positions and positions on and a few ulps either side of
    /// the cell faces and of the periodic box's ends (where the wrap and the floor decide),
    /// on boxes periodic along every axis, along x and y, and along none.
    #[test]
    fn cells_in_lanes_are_cell_of() {
        let mut rng = Rng::new(9);
        for periodic in [[true; 3], [true, true, false], [false; 3]] {
            let (l, range) = (0.37, 0.0213);
            let dom = Domain::new([-0.1; 3], [l - 0.1; 3], periodic).unwrap();
            let mut pos = Vec3Cols::zeros(0);
            for _ in 0..3000 {
                pos.push([0; 3].map(|_| rng.range(-0.1, l - 0.1)));
            }
            let grid = Grid::new(&pos, &dom, range).unwrap();
            let mut edge = Vec::new();
            for k in 0..=grid.n[0] {
                edge.push(grid.origin[0] + k as f64 * grid.width[0]);
            }
            edge.extend([-0.1, l - 0.1, l, -0.2]);
            for e in edge {
                for ulps in -3i64..=3 {
                    let x = f64::from_bits((e.to_bits() as i64 + ulps) as u64);
                    pos.push([x, x, rng.range(-0.1, l - 0.1)]);
                    pos.push([rng.range(-0.1, l - 0.1), x, x]);
                }
            }
            let want: Vec<[u32; 3]> = (0..pos.len())
                .map(|i| grid.cell_of(pos.get(i), &dom).map(|c| c as u32))
                .collect();
            for par in [false, true] {
                assert!(
                    grid.cells_of(&pos, &dom, par) == want,
                    "{periodic:?} par {par}"
                );
            }
        }
    }

    /// The lanes' minimum and maximum are the one-by-one chain's, bitwise, for every
    /// length from empty through two blocks and a tail, with NaN (ignored) and ±∞ placed
    /// in a block or in the tail.
    #[test]
    fn min_max_is_the_chain_s() {
        let mut rng = Rng::new(5);
        for n in 0..40 {
            for bad in [
                None,
                Some(f64::NAN),
                Some(f64::INFINITY),
                Some(f64::NEG_INFINITY),
            ] {
                let mut xs: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
                if let (Some(b), true) = (bad, n > 0) {
                    xs[rng.below(n)] = b;
                }
                let lo = xs.iter().fold(f64::INFINITY, |a, &x| a.min(x));
                let hi = xs.iter().fold(f64::NEG_INFINITY, |a, &x| a.max(x));
                let (l, h) = min_max(&xs);
                assert_eq!(
                    (l.to_bits(), h.to_bits()),
                    (lo.to_bits(), hi.to_bits()),
                    "{xs:?}"
                );
            }
        }
    }

    /// The counting sort gives the permutation of its definition: the keys (Morton code
    /// of the cell's (y, z), the cell's x, the index) sorted, on boxes periodic along
    /// every axis, along x and y (an open z, as the shear cell), and along none, with
    /// more particles than the parallel threshold in one of them. Exact equality.
    #[test]
    fn counting_sort_is_the_key_sort() {
        for (seed, n, periodic) in [
            (1u64, 3000usize, [true, true, true]),
            (2, 10_000, [true, true, false]),
            (3, 2000, [false, false, false]),
        ] {
            let mut rng = Rng::new(seed);
            let (l, skin) = (0.4, 0.003);
            let dom = Domain::new([0.0; 3], [l; 3], periodic).unwrap();
            let mut pos = Vec3Cols::zeros(0);
            let mut radius = Vec::new();
            for _ in 0..n {
                pos.push([rng.range(0.0, l), rng.range(0.0, l), rng.range(0.0, l)]);
                radius.push(rng.range(0.004, 0.01));
            }
            let grid =
                Grid::new(&pos, &dom, interaction_range(largest_radius(&radius), skin)).unwrap();
            let mut keys: Vec<(u64, usize, usize)> = (0..n)
                .map(|i| {
                    let c = grid.cell_of(pos.get(i), &dom);
                    (morton::encode(c[1] as u32, c[2] as u32, 0), c[0], i)
                })
                .collect();
            keys.sort_unstable();
            let want: Vec<usize> = keys.into_iter().map(|k| k.2).collect();
            assert_eq!(morton_order(&pos, &radius, &dom, skin).unwrap(), want);
        }
    }
}
