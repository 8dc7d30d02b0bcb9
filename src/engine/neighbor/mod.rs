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

pub mod morton;

use rayon::prelude::*;

use crate::engine::domain::Domain;
use crate::engine::real::{gather, Real, SimdReal, LANES, V3};
use crate::engine::store::{Kind, Vec3Cols};
use crate::error::{Error, Result};

/// Particles per task of the parallel build.
const BUILD_CHUNK: usize = 2048;

/// Cell grid over the particles.
#[derive(Clone, Debug)]
struct Grid {
    origin: [f64; 3],
    width: [f64; 3],
    n: [usize; 3],
}

impl Grid {
    fn new(pos: &Vec3Cols, domain: &Domain, range: f64) -> Result<Self> {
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

    #[inline]
    fn coord(&self, k: usize, x: f64, domain: &Domain) -> usize {
        let x = domain.wrap_coord(k, x);
        let c = ((x - self.origin[k]) / self.width[k]).floor();
        (c.max(0.0) as usize).min(self.n[k] - 1)
    }

    fn cell_of(&self, p: [f64; 3], domain: &Domain) -> [usize; 3] {
        [
            self.coord(0, p[0], domain),
            self.coord(1, p[1], domain),
            self.coord(2, p[2], domain),
        ]
    }

    fn linear(&self, c: [usize; 3]) -> usize {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    /// Distinct neighbouring cells of `c` (itself included), periodic wrap applied.
    fn stencil(&self, c: [usize; 3], domain: &Domain, out: &mut Vec<usize>) {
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

/// The permutation that sorts particles by the Morton code of their cell (ties by index).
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
        (morton::encode(c[0] as u32, c[1] as u32, c[2] as u32), i)
    };
    // The keys are distinct (index tie-break), so any sort gives the one order.
    let mut keys: Vec<(u64, usize)>;
    if pos.len() >= BUILD_CHUNK * 4 {
        keys = (0..pos.len()).into_par_iter().map(key).collect();
        keys.par_sort_unstable();
    } else {
        keys = (0..pos.len()).map(key).collect();
        keys.sort_unstable();
    }
    Ok(keys.into_iter().map(|(_, i)| i).collect())
}

fn interaction_range(radius: &[f64], skin: f64) -> f64 {
    2.0 * radius.iter().cloned().fold(0.0, f64::max) + skin
}

/// An expected horizontal flow u(z) = u0 + g (z − z0) (x and y components only), e.g.
/// the shear a cell's platforms impose. It changes only how often the list is rebuilt,
/// never which pairs it holds (see [`NeighborList::needs_rebuild`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HorizontalFlow {
    pub u0: [f64; 2],
    pub z0: f64,
    pub gradient: [f64; 2],
}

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

    /// True when a pair outside the list may have come into contact since the last build
    /// (or the list was never built for these particles).
    ///
    /// Without a flow: when some particle has moved more than half the skin. With a
    /// horizontal flow u(z) and `elapsed` time since the build, each particle's excess
    /// displacement e = Δx − u(z_build) t is bounded by e_max; a pair not listed was at
    /// least rᵢ + rⱼ + skin apart, it can only touch while |Δz| < 2 r_max, so the flow
    /// moved it by at most |g| t (2 r_max + 2 e_max) relative to its partner, and it is
    /// safe while 2 e_max + |g| t (2 r_max + 2 e_max) < skin. In a sheared cell most of a
    /// particle's motion is the imposed flow, so this rebuilds several times less often.
    /// In parallel from `parallel_min` particles (the same answer).
    pub fn needs_rebuild(
        &self,
        pos: &Vec3Cols,
        domain: &Domain,
        flow: Option<&HorizontalFlow>,
        elapsed: f64,
        parallel_min: usize,
    ) -> bool {
        if self.ref_pos.len() != pos.len() || self.builds == 0 {
            return true;
        }
        let (u0, g, z0) = match flow {
            Some(f) => (f.u0, f.gradient, f.z0),
            None => ([0.0; 2], [0.0; 2], 0.0),
        };
        let (len, inv) = domain.image_lengths();
        // The squared excess displacement of one particle (or a lane of them), as
        // `Domain::min_image` computes it.
        fn excess2<R: Real>(
            p: V3<R>,
            r: V3<R>,
            u0: [R; 2],
            g: [R; 2],
            z0: R,
            t: R,
            li: [V3<R>; 2],
        ) -> R {
            let zr = r[2] - z0;
            let d = [
                p[0] - r[0] - (u0[0] + g[0] * zr) * t,
                p[1] - r[1] - (u0[1] + g[1] * zr) * t,
                p[2] - r[2],
            ];
            let [len, inv] = li;
            let d = [
                d[0] - len[0] * (d[0] * inv[0]).round(),
                d[1] - len[1] * (d[1] * inv[1]).round(),
                d[2] - len[2] * (d[2] * inv[2]).round(),
            ];
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        }
        let rp = &self.ref_pos;
        // The largest over particles a..b: lanes of LANES, then the rest one by one. A
        // maximum is exact in any order (`f64::max` and `wide`'s `max` both skip a NaN, and
        // the values are never −0), so lanes and the parallel split give the serial answer.
        let range_max = |a: usize, b: usize| -> f64 {
            let s = SimdReal::splat;
            let (u0s, gs) = (u0.map(s), g.map(s));
            let lis = [len.map(s), inv.map(s)];
            let mut acc = s(0.0);
            let full = a + (b - a) / LANES * LANES;
            let lane = |c: &[f64], i: usize| {
                SimdReal::from(<[f64; LANES]>::try_from(&c[i..i + LANES]).expect("lanes"))
            };
            for i in (a..full).step_by(LANES) {
                let p = [lane(&pos.x, i), lane(&pos.y, i), lane(&pos.z, i)];
                let r = [lane(&rp.x, i), lane(&rp.y, i), lane(&rp.z, i)];
                acc = acc.max(excess2(p, r, u0s, gs, s(z0), s(elapsed), lis));
            }
            let mut m = acc.to_array().into_iter().fold(0.0, f64::max);
            for i in full..b {
                let e = excess2(pos.get(i), rp.get(i), u0, g, z0, elapsed, [len, inv]);
                m = m.max(e);
            }
            m
        };
        let n = pos.len();
        let e2max = if n >= parallel_min {
            (0..n.div_ceil(BUILD_CHUNK))
                .into_par_iter()
                .map(|c| range_max(c * BUILD_CHUNK, ((c + 1) * BUILD_CHUNK).min(n)))
                .reduce(|| 0.0, f64::max)
        } else {
            range_max(0, n)
        };
        let emax = e2max.sqrt();
        let gt = (g[0] * g[0] + g[1] * g[1]).sqrt() * elapsed;
        2.0 * emax + gt * (2.0 * self.rmax + 2.0 * emax) >= self.skin
    }

    /// Rebuild from the current positions. Pairs of two kinematic particles are left out
    /// (their relative motion is prescribed, so they exert nothing the scene uses).
    pub fn build(
        &mut self,
        pos: &Vec3Cols,
        radius: &[f64],
        kind: &[Kind],
        domain: &Domain,
    ) -> Result<()> {
        self.build_with(pos, radius, kind, domain, usize::MAX, true)
    }

    /// [`Self::build`], in parallel over ranges of cells when there are at least
    /// `parallel_min` particles, with the candidate test in SIMD lanes when `simd` (else
    /// the scalar reference). The ranges' pairs are concatenated in cell order and the
    /// lanes give the scalar answers, so the list is the same pair for pair either way.
    pub fn build_with(
        &mut self,
        pos: &Vec3Cols,
        radius: &[f64],
        kind: &[Kind],
        domain: &Domain,
        parallel_min: usize,
        simd: bool,
    ) -> Result<()> {
        let np = pos.len();
        let par = np >= parallel_min;
        let range = interaction_range(radius, self.skin);
        let grid = Grid::new(pos, domain, range)?;
        let ncell = grid.n[0] * grid.n[1] * grid.n[2];
        // Counting sort of particle indices by cell.
        let cell_of = |i: usize| grid.linear(grid.cell_of(pos.get(i), domain));
        let cells: Vec<usize> = if par {
            (0..np).into_par_iter().map(cell_of).collect()
        } else {
            (0..np).map(cell_of).collect()
        };
        let mut start = vec![0usize; ncell + 1];
        for &c in &cells {
            start[c + 1] += 1;
        }
        for c in 0..ncell {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0usize; np];
        for (i, &c) in cells.iter().enumerate() {
            members[fill[c]] = i;
            fill[c] += 1;
        }
        self.i.clear();
        self.j.clear();
        let skin = self.skin;
        // The candidate test (scalar reference), and the same arithmetic on LANES
        // candidates at a time (bitwise the same answers, as the SIMD filter).
        let near = |i: usize, j: usize| -> bool {
            let d = domain.min_image([
                pos.x[j] - pos.x[i],
                pos.y[j] - pos.y[i],
                pos.z[j] - pos.z[i],
            ]);
            let cut = radius[i] + radius[j] + skin;
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut
        };
        let (len, inv) = domain.image_lengths();
        let near_lanes = |ci: &[u32], cj: &[u32]| -> u32 {
            let (ci, cj): (&[u32; LANES], &[u32; LANES]) =
                (ci.try_into().expect("lanes"), cj.try_into().expect("lanes"));
            let lane = gather;
            let sp = SimdReal::splat;
            let mut d2 = sp(0.0);
            for (k, col) in pos.cols().into_iter().enumerate() {
                let d = lane(col, cj) - lane(col, ci);
                let d = d - sp(len[k]) * (d * sp(inv[k])).round();
                d2 = if k == 0 { d * d } else { d2 + d * d };
            }
            let cut = lane(radius, ci) + lane(radius, cj) + sp(skin);
            d2.simd_lt(cut * cut).to_bitmask()
        };
        // Test the buffered candidates in order, appending the near ones.
        let flush =
            |ci: &mut Vec<u32>, cj: &mut Vec<u32>, out_i: &mut Vec<u32>, out_j: &mut Vec<u32>| {
                let full = if simd { ci.len() / LANES * LANES } else { 0 };
                for b in (0..full).step_by(LANES) {
                    let mut mask = near_lanes(&ci[b..b + LANES], &cj[b..b + LANES]);
                    while mask != 0 {
                        let l = mask.trailing_zeros() as usize;
                        out_i.push(ci[b + l]);
                        out_j.push(cj[b + l]);
                        mask &= mask - 1;
                    }
                }
                for q in full..ci.len() {
                    if near(ci[q] as usize, cj[q] as usize) {
                        out_i.push(ci[q]);
                        out_j.push(cj[q]);
                    }
                }
                ci.clear();
                cj.clear();
            };
        let push_if_near = |i: usize, j: usize, out_i: &mut Vec<u32>, out_j: &mut Vec<u32>| {
            if kind[i] == Kind::Kinematic && kind[j] == Kind::Kinematic {
                return;
            }
            if near(i, j) {
                out_i.push(i as u32);
                out_j.push(j as u32);
            }
        };
        let half_ok = (0..3).all(|k| !domain.periodic[k] || grid.n[k] >= 3);
        if half_ok {
            // Half stencil: each cell with itself (j after i) and its 13 forward
            // neighbours, so every pair is visited once without a j > i test.
            let forward: Vec<[i64; 3]> = (-1i64..=1)
                .flat_map(|dz| {
                    (-1i64..=1).flat_map(move |dy| (-1i64..=1).map(move |dx| [dx, dy, dz]))
                })
                .filter(|o| (o[2], o[1], o[0]) > (0, 0, 0))
                .collect();
            // Per axis, the coordinate at offset −1, 0, +1 of each coordinate (wrapped on
            // periodic axes, `None` off an open edge): no division per neighbour cell.
            let steps: [Vec<[Option<usize>; 3]>; 3] = std::array::from_fn(|k| {
                let nk = grid.n[k] as i64;
                (0..nk)
                    .map(|c| {
                        std::array::from_fn(|d| {
                            let v = c + d as i64 - 1;
                            if domain.periodic[k] {
                                Some(v.rem_euclid(nk) as usize)
                            } else {
                                (0..nk).contains(&v).then_some(v as usize)
                            }
                        })
                    })
                    .collect()
            });
            let neighbour = |cc: [usize; 3], o: [i64; 3]| -> Option<usize> {
                let x = steps[0][cc[0]][(o[0] + 1) as usize]?;
                let y = steps[1][cc[1]][(o[1] + 1) as usize]?;
                let z = steps[2][cc[2]][(o[2] + 1) as usize]?;
                Some(grid.linear([x, y, z]))
            };
            // Cells c0..c1 in linear order (x fastest), appending their pairs: candidates
            // are buffered in visiting order and tested in lanes.
            let cell_range = |c0: usize, c1: usize, out_i: &mut Vec<u32>, out_j: &mut Vec<u32>| {
                let (mut ci, mut cj) = (Vec::with_capacity(2048), Vec::with_capacity(2048));
                let candidate = |i: usize, j: usize, ci: &mut Vec<u32>, cj: &mut Vec<u32>| {
                    if kind[i] != Kind::Kinematic || kind[j] != Kind::Kinematic {
                        ci.push(i as u32);
                        cj.push(j as u32);
                    }
                };
                for c in c0..c1 {
                    let cc = [
                        c % grid.n[0],
                        (c / grid.n[0]) % grid.n[1],
                        c / (grid.n[0] * grid.n[1]),
                    ];
                    let mine = &members[start[c]..start[c + 1]];
                    for (a, &i) in mine.iter().enumerate() {
                        for &j in &mine[a + 1..] {
                            candidate(i, j, &mut ci, &mut cj);
                        }
                    }
                    for o in &forward {
                        let Some(cn) = neighbour(cc, *o) else {
                            continue;
                        };
                        let theirs = &members[start[cn]..start[cn + 1]];
                        for &i in mine {
                            for &j in theirs {
                                candidate(i, j, &mut ci, &mut cj);
                            }
                        }
                    }
                    if ci.len() >= 1024 {
                        flush(&mut ci, &mut cj, out_i, out_j);
                    }
                }
                flush(&mut ci, &mut cj, out_i, out_j);
            };
            if par {
                // About BUILD_CHUNK particles' cells per task.
                let per = (ncell * BUILD_CHUNK).div_ceil(np.max(1)).max(1);
                let parts: Vec<(Vec<u32>, Vec<u32>)> = (0..ncell.div_ceil(per))
                    .into_par_iter()
                    .map(|t| {
                        let (mut vi, mut vj) = (Vec::new(), Vec::new());
                        cell_range(t * per, ((t + 1) * per).min(ncell), &mut vi, &mut vj);
                        (vi, vj)
                    })
                    .collect();
                let total = parts.iter().map(|p| p.0.len()).sum();
                self.i.reserve(total);
                self.j.reserve(total);
                for (vi, vj) in parts {
                    self.i.extend_from_slice(&vi);
                    self.j.extend_from_slice(&vj);
                }
            } else {
                cell_range(0, ncell, &mut self.i, &mut self.j);
            }
        } else {
            // Fewer than three cells along a periodic axis: neighbours coincide, so use
            // the distinct cells of the full stencil and keep j > i.
            let mut stencil = Vec::with_capacity(27);
            for i in 0..np {
                let pi = pos.get(i);
                let ci = [
                    grid.coord(0, pi[0], domain),
                    grid.coord(1, pi[1], domain),
                    grid.coord(2, pi[2], domain),
                ];
                grid.stencil(ci, domain, &mut stencil);
                for &c in &stencil {
                    for &j in &members[start[c]..start[c + 1]] {
                        if j > i {
                            push_if_near(i, j, &mut self.i, &mut self.j);
                        }
                    }
                }
            }
        }
        self.ref_pos = pos.clone();
        self.rmax = radius.iter().cloned().fold(0.0, f64::max);
        self.builds += 1;
        Ok(())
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
