//! Pass 1 of the pair loop: the neighbour pairs that touch now.

use rayon::prelude::*;

use super::CHUNK;
use crate::engine::domain::Domain;
use crate::engine::neighbor::within::{near, select_within, Records};
use crate::engine::neighbor::NeighborList;
use crate::engine::real::Real;
use crate::engine::simd::Kernel;
use crate::engine::store::Vec3Cols;

/// The filter over pairs `start..end` of the list: the inner loop each task launches.
struct Touching<'a> {
    nl: &'a NeighborList,
    rec: &'a [[f64; 4]],
    dom: &'a Domain,
    span: (usize, usize),
    out: &'a mut Vec<u32>,
}

impl Kernel for Touching<'_> {
    type Out = ();
    #[inline(always)]
    fn run<L: Real>(self) {
        let Touching {
            nl,
            span: (start, end),
            out,
            ..
        } = self;
        let (gi, gj) = (&nl.i[start..end], &nl.j[start..end]);
        select_within::<L, _>(&Records(self.rec), self.dom, 0.0, gi, gj, |q| {
            out.push((start + q) as u32)
        });
    }
}

/// Indices (ascending) of the neighbour pairs whose spheres overlap now, tested in blocks
/// of `L::WIDTH` lanes; in parallel chunks concatenated in order from `parallel_min`
/// pairs. Only the list's live pairs are tested ([`NeighborList::live`]: the others are
/// provably apart). The list is the same on every path.
pub fn filter<L: Real>(
    nl: &NeighborList,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    parallel_min: usize,
    out: &mut Vec<u32>,
) {
    filter_with::<L>(nl, pos, radius, dom, parallel_min, &mut Vec::new(), out)
}

/// [`filter`] with its scratch: `rec` becomes each particle's (x, y, z, r) as one record
/// ([`fill_records`]), so a block of pairs loads 8 records and transposes them (on the
/// AVX paths) instead of gathering four columns per side ([`Real::gather4`]; the same
/// values, the same bits).
pub fn filter_with<L: Real>(
    nl: &NeighborList,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    parallel_min: usize,
    rec: &mut Vec<[f64; 4]>,
    out: &mut Vec<u32>,
) {
    fill_records(pos, radius, parallel_min, rec);
    filter_records::<L>(nl, rec, dom, parallel_min, out)
}

/// `rec[k] = at(k)` for every particle k < `np`, in parallel chunks from `parallel_min`
/// particles: the one fill of every record table the pair passes read.
fn fill_each(
    rec: &mut Vec<[f64; 4]>,
    np: usize,
    parallel_min: usize,
    at: impl Fn(usize) -> [f64; 4] + Sync,
) {
    rec.resize(np, [0.0; 4]);
    let fill = |k0: usize, part: &mut [[f64; 4]]| {
        for (k, r) in (k0..).zip(part.iter_mut()) {
            *r = at(k);
        }
    };
    if np < parallel_min {
        fill(0, rec);
    } else {
        rec.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, part)| fill(c * CHUNK, part));
    }
}

/// `rec[k]` = particle k's (x, y, z, r): the filter's records, which the force pass
/// reads too ([`super::PairView::rec`]). In parallel chunks from `parallel_min`
/// particles.
pub fn fill_records(pos: &Vec3Cols, radius: &[f64], parallel_min: usize, rec: &mut Vec<[f64; 4]>) {
    fill_each(rec, radius.len(), parallel_min, |k| {
        [pos.x[k], pos.y[k], pos.z[k], radius[k]]
    });
}

/// The force pass's motion records ([`super::PairView::motion`], [`super::PairView::spin`]):
/// `motion[k]` = particle k's (vx, vy, vz, m) and, with `omega`, `spin[k]` = its
/// (ωx, ωy, ωz, 0) (else `spin` is emptied). In parallel chunks from `parallel_min`
/// particles.
pub fn fill_motion_records(
    vel: &Vec3Cols,
    omega: Option<&Vec3Cols>,
    mass: &[f64],
    parallel_min: usize,
    motion: &mut Vec<[f64; 4]>,
    spin: &mut Vec<[f64; 4]>,
) {
    let np = mass.len();
    fill_each(motion, np, parallel_min, |k| {
        [vel.x[k], vel.y[k], vel.z[k], mass[k]]
    });
    match omega {
        None => spin.clear(),
        Some(w) => fill_each(spin, np, parallel_min, |k| [w.x[k], w.y[k], w.z[k], 0.0]),
    }
}

/// [`filter_with`] on records already filled ([`fill_records`]).
pub fn filter_records<L: Real>(
    nl: &NeighborList,
    rec: &[[f64; 4]],
    dom: &Domain,
    parallel_min: usize,
    out: &mut Vec<u32>,
) {
    let range = |start: usize, end: usize, out: &mut Vec<u32>| {
        L::launch(Touching {
            nl,
            rec,
            dom,
            span: (start, end),
            out,
        })
    };
    let n = nl.live();
    out.clear();
    if n < parallel_min {
        range(0, n, out);
    } else {
        let parts: Vec<Vec<u32>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut v = Vec::new();
                range(c * CHUNK, ((c + 1) * CHUNK).min(n), &mut v);
                v
            })
            .collect();
        for p in parts {
            out.extend_from_slice(&p);
        }
    }
}

/// The filter's two halves apart, for the roofline (`Simulation::roofline`): over the full
/// blocks of the live pairs, (1) only the loads (both records of each pair read and
/// transposed as the filter reads them, [`Real::gather4`], summed so none is dropped) and
/// (2) only the distance test ([`near`] on lanes loaded from contiguous columns `cols` of
/// the first pairs' x, y, z, r of i then of j, cycled through so they stay in L1). Each
/// is timed once per launch, then (3) both in one loop, independent of each other; `Out` =
/// (loads s, test s, both s, a sum to keep).
pub(crate) struct FilterFloors<'a> {
    pub nl: &'a NeighborList,
    pub rec: &'a [[f64; 4]],
    pub dom: &'a Domain,
    /// Columns x, y, z, r of particle i, then of j, of the first `len` pairs (a multiple
    /// of the lane count).
    pub cols: &'a [Vec<f64>; 8],
}

/// The records of block `b`'s pairs, every value summed (the filter's loads alone).
#[inline(always)]
fn loaded<L: Real>(rec: &[[f64; 4]], gi: &[u32], gj: &[u32], b: usize) -> L {
    let w = L::WIDTH;
    let [a, c, d, e] = L::gather4(rec, &gi[b..b + w]);
    let [f, g, h, k] = L::gather4(rec, &gj[b..b + w]);
    ((a + c) + (d + e)) + ((f + g) + (h + k))
}

/// The distance test on the cached pairs from `at` (the filter's arithmetic alone): the
/// lanes in range.
#[inline(always)]
fn tested<L: Real>(cols: &[Vec<f64>; 8], dom: &Domain, at: usize) -> u32 {
    let xi = [
        L::load(&cols[0], at),
        L::load(&cols[1], at),
        L::load(&cols[2], at),
    ];
    let xj = [
        L::load(&cols[4], at),
        L::load(&cols[5], at),
        L::load(&cols[6], at),
    ];
    let (ri, rj) = (L::load(&cols[3], at), L::load(&cols[7], at));
    L::bitmask(near(dom, 0.0, xi, ri, xj, rj)).count_ones()
}

impl Kernel for FilterFloors<'_> {
    type Out = (f64, f64, f64, f64);
    #[inline(always)]
    fn run<L: Real>(self) -> (f64, f64, f64, f64) {
        let FilterFloors { nl, rec, dom, cols } = self;
        let w = L::WIDTH;
        let n = nl.live();
        let full = n / w * w;
        let (gi, gj) = (&nl.i[..full], &nl.j[..full]);
        let t = std::time::Instant::now();
        let mut acc = L::splat(0.0);
        for b in (0..full).step_by(w) {
            acc = acc + loaded::<L>(rec, gi, gj, b);
        }
        let loads_s = t.elapsed().as_secs_f64();
        let cached = cols[0].len() / w * w;
        let mut hits = 0u32;
        // The cached pairs cycled through (they stay in L1), one block per block of the
        // list.
        let next = |at: usize| if at + w == cached { 0 } else { at + w };
        let t = std::time::Instant::now();
        if cached > 0 {
            let mut at = 0;
            for _ in (0..full).step_by(w) {
                hits += tested::<L>(cols, dom, at);
                at = next(at);
            }
        }
        let test_s = t.elapsed().as_secs_f64();
        // Both halves in one loop, independent of each other: block b's record loads
        // (summed) beside the test on cached lanes.
        let t = std::time::Instant::now();
        if cached > 0 {
            let mut at = 0;
            for b in (0..full).step_by(w) {
                acc = acc + loaded::<L>(rec, gi, gj, b);
                hits += tested::<L>(cols, dom, at);
                at = next(at);
            }
        }
        let both_s = t.elapsed().as_secs_f64();
        let mut sum = 0.0;
        for l in 0..w {
            sum += acc.lane(l);
        }
        (loads_s, test_s, both_s, sum + hits as f64)
    }
}
