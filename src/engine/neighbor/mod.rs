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
pub use rebuild::{HorizontalFlow, Motion};

use rayon::prelude::*;

use crate::engine::real::{dot, Real};
use crate::engine::simd::Kernel;
use crate::engine::store::Vec3Cols;

/// Half neighbour list with a Verlet skin.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighborList {
    pub skin: f64,
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    ref_pos: Vec3Cols,
    pub builds: u64,
    /// Largest radius at the last build.
    rmax: f64,
    /// The pairs are sorted by their gap at the build (stable, in [`GAP_CLASSES`] classes
    /// of `skin / GAP_CLASSES`): class `k` ends at `gap_end[k]`.
    gap_end: Vec<u32>,
    /// The leading pairs that may touch now (see [`NeighborList::limit_to`]); the rest
    /// provably do not.
    live: usize,
}

/// Classes of the gap at the build that the pairs are sorted into.
pub const GAP_CLASSES: usize = 8;

/// List indices per parallel task of [`NeighborList::relabel`].
const RELABEL_CHUNK: usize = 1 << 16;

/// Pairs per task of the parallel gap classification (a multiple of every lane width).
const CLASSIFY_CHUNK: usize = 8192;

/// The gap class of each pair `(i[q], j[q])` into `out[q]`: blocks of `L::WIDTH` pairs,
/// then the rest one at a time. A pair whose gap |d| − rᵢ − rⱼ at the build is `gap` is in
/// class `(gap / step) as usize`, capped at `GAP_CLASSES − 1`, with `step = skin /
/// GAP_CLASSES` (class 0 for gap ≤ 0 or skin 0; the scalar definition is the test's
/// `gap_class`). That is ≥ c exactly when gap / step ≥ c, so the number of thresholds
/// 1..GAP_CLASSES−1 the quotient reaches is the class bit for bit, in lanes.
struct Classify<'a> {
    pos: &'a Vec3Cols,
    radius: &'a [f64],
    domain: &'a crate::engine::domain::Domain,
    skin: f64,
    i: &'a [u32],
    j: &'a [u32],
    out: &'a mut [u8],
}

impl Kernel for Classify<'_> {
    type Out = ();
    #[inline(always)]
    fn run<L: Real>(mut self) {
        let w = L::WIDTH;
        let n = self.i.len();
        let full = n / w * w;
        for b in (0..full).step_by(w) {
            self.classes::<L>(b);
        }
        for q in full..n {
            self.classes::<f64>(q);
        }
    }
}

impl Classify<'_> {
    /// The classes of pairs `b..b + R::WIDTH`.
    #[inline(always)]
    fn classes<R: Real>(&mut self, b: usize) {
        let w = R::WIDTH;
        let (ii, jj) = (self.i, self.j);
        let (gi, gj) = (&ii[b..b + w], &jj[b..b + w]);
        let p = self.pos;
        // Written out, not as closures (see `within::within`).
        let d = self.domain.min_image([
            R::gather(&p.x, gi) - R::gather(&p.x, gj),
            R::gather(&p.y, gi) - R::gather(&p.y, gj),
            R::gather(&p.z, gi) - R::gather(&p.z, gj),
        ]);
        let gap = dot(d, d).sqrt() - (R::gather(self.radius, gi) + R::gather(self.radius, gj));
        let step = self.skin / GAP_CLASSES as f64;
        let mut c = R::splat(0.0);
        if step > 0.0 {
            let q = gap / R::splat(step);
            for k in 1..GAP_CLASSES {
                c = c + R::select(q.lt(R::splat(k as f64)), R::splat(0.0), R::splat(1.0));
            }
        }
        for (l, o) in self.out[b..b + w].iter_mut().enumerate() {
            *o = c.lane(l) as u8;
        }
    }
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

    /// The leading pairs that may touch now: all of them after a build, fewer once
    /// [`Self::limit_to`] has been told how far the particles have moved.
    pub fn live(&self) -> usize {
        self.live.min(self.i.len())
    }

    /// Keep only the pairs that can touch when no listed pair's separation has changed
    /// by more than `bound` since the build: a pair whose gap at the build was at least
    /// `bound` is still apart. The pairs are sorted by that gap, so these are a prefix.
    /// A margin of 1e-9 of the interaction range covers the rounding of the gaps.
    pub fn limit_to(&mut self, bound: f64) {
        let step = self.skin / GAP_CLASSES as f64;
        let margin = 1e-9 * (2.0 * self.rmax + self.skin);
        let k = ((bound + margin) / step).floor();
        self.live =
            if self.gap_end.len() == GAP_CLASSES && step > 0.0 && k < (GAP_CLASSES - 1) as f64 {
                self.gap_end[k.max(0.0) as usize] as usize
            } else {
                self.i.len()
            };
    }

    /// Sort the pairs (stably) by their gap |d| − rᵢ − rⱼ at the build, in classes of
    /// `skin / GAP_CLASSES` (the last holds the rest, touching pairs are in the first):
    /// the classes in lanes ([`Classify`], in parallel from `par`), then a counting sort.
    fn sort_by_gap<L: Real>(
        &mut self,
        pos: &Vec3Cols,
        radius: &[f64],
        domain: &crate::engine::domain::Domain,
        par: bool,
    ) {
        let n = self.i.len();
        let mut classes = vec![0u8; n];
        let classify = |q0: usize, out: &mut [u8]| {
            let q1 = q0 + out.len();
            L::launch(Classify {
                pos,
                radius,
                domain,
                skin: self.skin,
                i: &self.i[q0..q1],
                j: &self.j[q0..q1],
                out,
            })
        };
        if par {
            classes
                .par_chunks_mut(CLASSIFY_CHUNK)
                .enumerate()
                .for_each(|(t, out)| classify(t * CLASSIFY_CHUNK, out));
        } else {
            classify(0, &mut classes);
        }
        let mut end = [0u32; GAP_CLASSES];
        for &c in &classes {
            end[c as usize] += 1;
        }
        for c in 1..GAP_CLASSES {
            end[c] += end[c - 1];
        }
        let mut fill = [0u32; GAP_CLASSES];
        fill[1..].copy_from_slice(&end[..GAP_CLASSES - 1]);
        let (mut si, mut sj) = (vec![0u32; n], vec![0u32; n]);
        for (k, &c) in classes.iter().enumerate() {
            let at = fill[c as usize] as usize;
            si[at] = self.i[k];
            sj[at] = self.j[k];
            fill[c as usize] += 1;
        }
        self.i = si;
        self.j = sj;
        self.gap_end = end.to_vec();
        self.live = n;
    }

    /// Drop the pairs with a particle at index `n` or above (particles cut off the end of
    /// the store); the others keep their order. Returns each old pair's new index
    /// (`u32::MAX` for a dropped pair).
    pub fn retain_below(&mut self, n: usize) -> Vec<u32> {
        let n = n as u32;
        let mut map = vec![u32::MAX; self.len()];
        // The kept pairs stay in their gap classes and before the live end they were before.
        let mut kept_before = vec![0u32; self.len() + 1];
        let mut kept = 0;
        for (k, to) in map.iter_mut().enumerate() {
            let (i, j) = (self.i[k], self.j[k]);
            if i < n && j < n {
                self.i[kept] = i;
                self.j[kept] = j;
                *to = kept as u32;
                kept += 1;
            }
            kept_before[k + 1] = kept as u32;
        }
        for end in &mut self.gap_end {
            *end = kept_before[(*end as usize).min(map.len())];
        }
        self.live = kept_before[self.live.min(map.len())] as usize;
        self.i.truncate(kept);
        self.j.truncate(kept);
        for col in self.ref_pos.cols_vec_mut() {
            col.truncate((n as usize).min(col.len()));
        }
        map
    }

    /// Follow a reorder of the particles (new index k holds old `order[k]`): pair indices
    /// and reference positions are relabelled, so the list and any data aligned with its
    /// pairs stay valid without a rebuild. In parallel chunks from `parallel_min` pairs
    /// (each index and position moves on its own: the same list on every path).
    pub fn relabel(&mut self, order: &[usize], parallel_min: usize) {
        let mut inv = vec![0u32; order.len()];
        for (k, &o) in order.iter().enumerate() {
            inv[o] = k as u32;
        }
        let par = self.i.len() >= parallel_min;
        let map = |part: &mut [u32]| part.iter_mut().for_each(|x| *x = inv[*x as usize]);
        for idx in [&mut self.i, &mut self.j] {
            if par {
                idx.par_chunks_mut(RELABEL_CHUNK).for_each(map);
            } else {
                map(idx);
            }
        }
        if self.ref_pos.len() == order.len() {
            let permute = |col: &mut Vec<f64>| *col = order.iter().map(|&o| col[o]).collect();
            let cols = self.ref_pos.cols_vec_mut();
            if par {
                cols.into_par_iter().for_each(permute);
            } else {
                cols.into_iter().for_each(permute);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::domain::Domain;
    use crate::engine::real::SimdReal;
    use crate::engine::rng::Rng;

    /// The class of a pair whose gap |d| − rᵢ − rⱼ at the build is `gap`, with classes of
    /// `skin / GAP_CLASSES` (touching pairs in the first, the last holds the rest).
    /// The definition [`Classify`] computes in lanes.
    #[inline(always)]
    fn gap_class(gap: f64, skin: f64) -> usize {
        let step = skin / GAP_CLASSES as f64;
        if step > 0.0 && gap > 0.0 {
            ((gap / step) as usize).min(GAP_CLASSES - 1)
        } else {
            0
        }
    }

    /// The lanes' classes (8 lanes and the one-at-a-time tail) equal `gap_class` of the
    /// minimum-image gap, pair for pair: random pairs across a periodic box, and pairs
    /// placed exactly at the class thresholds k·step (dyadic sizes, so the gap is exact)
    /// and a few ulps either side, where a different rounding or a `>` for `≥` would
    /// move a pair across a class. Exact equality; skin 0 puts every pair in class 0.
    #[test]
    fn lane_classes_are_gap_class() {
        let dom = Domain::new([0.0; 3], [0.1; 3], [true, true, false]).unwrap();
        let mut rng = Rng::new(7);
        let mut pos = Vec3Cols::zeros(0);
        let mut radius = Vec::new();
        let (mut i, mut j) = (Vec::new(), Vec::new());
        // Dyadic sizes: at the thresholds the gap and gap/step are then exact.
        let unit = 2f64.powi(-12);
        let step = 4.0 * unit;
        let skin = step * GAP_CLASSES as f64;
        for q in 0..403u32 {
            let (mut ri, mut rj) = (rng.range(0.004, 0.006), rng.range(0.004, 0.006));
            let mut a = [
                rng.range(0.0, 0.1),
                rng.range(0.0, 0.1),
                rng.range(0.0, 0.1),
            ];
            let sep = if q % 2 == 0 {
                ri + rj + rng.range(-0.2, 1.2) * skin
            } else {
                ri = (16 + q % 8) as f64 * unit;
                rj = (16 + q / 8 % 8) as f64 * unit;
                a[0] = (q % 200) as f64 * unit;
                let k = (q / 2 % GAP_CLASSES as u32) as f64;
                // Exactly at the threshold, or a few ulps either side.
                let ulps = (q / 16 % 5) as f64 - 2.0;
                (ri + rj + k * step) * (1.0 + ulps * f64::EPSILON)
            };
            // Along x, across the periodic edge for some.
            pos.push(a);
            pos.push([a[0] + sep, a[1], a[2]]);
            radius.push(ri);
            radius.push(rj);
            i.push(2 * q);
            j.push(2 * q + 1);
        }
        for skin in [skin, 0.0] {
            let want: Vec<u8> = (0..i.len())
                .map(|q| {
                    let (a, b) = (pos.get(i[q] as usize), pos.get(j[q] as usize));
                    let d = dom.min_image([a[0] - b[0], a[1] - b[1], a[2] - b[2]]);
                    let gap = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                        - (radius[i[q] as usize] + radius[j[q] as usize]);
                    gap_class(gap, skin) as u8
                })
                .collect();
            let classes = |lanes: bool| {
                let mut out = vec![u8::MAX; i.len()];
                let k = Classify {
                    pos: &pos,
                    radius: &radius,
                    domain: &dom,
                    skin,
                    i: &i,
                    j: &j,
                    out: &mut out,
                };
                if lanes {
                    SimdReal::launch(k)
                } else {
                    f64::launch(k)
                }
                out
            };
            assert_eq!(classes(true), want);
            assert_eq!(classes(false), want);
            if skin > 0.0 {
                // Every class is exercised.
                assert!((0..GAP_CLASSES as u8).all(|c| want.contains(&c)));
            }
        }
    }
}
