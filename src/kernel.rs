//! The pair loop, in three passes, so that threads and (later) SIMD lanes never change
//! the result:
//! 1. **filter** — a distance test over all neighbour pairs writes the compact list of
//!    touching pairs (most candidate pairs do not touch: ~6 % in the collisional seed
//!    cell, PERFORMANCE-NOTES);
//! 2. **force** — the contact law (paper Eq. 1–3) for each touching pair, written to its
//!    own slot of an output buffer: independent per pair, so it runs in parallel chunks;
//! 3. **scatter** — forces, torques and energy sums added to the particles serially in
//!    pair order, so every floating-point sum has one order whatever the thread count.
//!
//! Passes 1 and 2 run on the caller's rayon pool when there is enough work; the result is
//! bitwise identical to running them serially.

use rayon::prelude::*;

use crate::contact::{hertz_mindlin, ContactInput};
use crate::domain::Domain;
use crate::history::{HistoryCols, ShearState};
use crate::material::PairTable;
use crate::neighbor::NeighborList;
use crate::store::{self, cross, dot, Vec3Cols};

/// Work items per parallel task.
const CHUNK: usize = 1024;

/// Everything the force pass reads.
pub struct PairView<'a> {
    pub pos: &'a Vec3Cols,
    pub vel: &'a Vec3Cols,
    pub omega: &'a Vec3Cols,
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub material: &'a [u16],
    pub table: &'a PairTable,
    pub domain: &'a Domain,
    pub dt: f64,
    pub rotation: bool,
    /// Below this many items a pass runs serially (rayon's fork–join costs microseconds).
    pub parallel_min: usize,
}

/// The law's result for one touching pair, what the scatter needs.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairOut {
    pub force: [f64; 3],
    pub torque_i: [f64; 3],
    pub torque_j: [f64; 3],
    pub history: ShearState,
    pub point: [f64; 3],
    pub branch: [f64; 3],
    pub overlap_ratio: f64,
    pub elastic_energy: f64,
    pub damping_power_n: f64,
    pub damping_power_t: f64,
    pub slip_energy: f64,
    pub stiffness_energy: f64,
}

/// The scalar overlap test of pair `k`: the reference the SIMD lanes reproduce.
#[inline(always)]
fn touches(nl: &NeighborList, pos: &Vec3Cols, radius: &[f64], dom: &Domain, k: usize) -> bool {
    let (i, j) = (nl.i[k] as usize, nl.j[k] as usize);
    let d = dom.min_image([
        pos.x[i] - pos.x[j],
        pos.y[i] - pos.y[j],
        pos.z[i] - pos.z[j],
    ]);
    let rsum = radius[i] + radius[j];
    dot(d, d) < rsum * rsum
}

/// Run `range(start, end, out)` over `0..n` serially, or in parallel chunks concatenated
/// in order when `n >= parallel_min`: the output is the same either way.
fn over_pairs(
    n: usize,
    parallel_min: usize,
    out: &mut Vec<u32>,
    range: impl Fn(usize, usize, &mut Vec<u32>) + Sync,
) {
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

/// Pass 1: indices of the neighbour pairs that overlap now (scalar reference).
pub fn filter(
    nl: &NeighborList,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    parallel_min: usize,
    out: &mut Vec<u32>,
) {
    over_pairs(nl.len(), parallel_min, out, |start, end, out| {
        out.extend(
            (start..end)
                .filter(|&k| touches(nl, pos, radius, dom, k))
                .map(|k| k as u32),
        );
    });
}

/// Lanes of the SIMD filter: f64x8 (AVX-512; `wide` falls back to narrower
/// instructions on other CPUs with the same results).
pub const LANES: usize = 8;

/// Pass 1, SIMD: the same test as [`filter`] on `LANES` pairs at a time, the same
/// arithmetic in the same order per pair, so the touching list is identical (held to the
/// scalar path by `tests/simd_parity.rs`). The gathers are scalar loads into lanes
/// (`wide` has no gather); the remainder runs through the scalar test.
pub fn filter_simd(
    nl: &NeighborList,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    parallel_min: usize,
    out: &mut Vec<u32>,
) {
    over_pairs(nl.len(), parallel_min, out, |start, end, out| {
        filter_simd_range(nl, pos, radius, dom, start, end, out)
    });
}

/// The SIMD test on pairs `start..end`, appending touching indices to `out`.
fn filter_simd_range(
    nl: &NeighborList,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    start: usize,
    end: usize,
    out: &mut Vec<u32>,
) {
    use wide::f64x8;
    let (len, inv) = dom.image_lengths();
    let (lx, ly, lz) = (
        f64x8::splat(len[0]),
        f64x8::splat(len[1]),
        f64x8::splat(len[2]),
    );
    let (ix, iy, iz) = (
        f64x8::splat(inv[0]),
        f64x8::splat(inv[1]),
        f64x8::splat(inv[2]),
    );
    let full = start + (end - start) / LANES * LANES;
    let mut k0 = start;
    while k0 < full {
        let gi = &nl.i[k0..k0 + LANES];
        let gj = &nl.j[k0..k0 + LANES];
        let lane = |col: &[f64], g: &[u32]| -> f64x8 {
            f64x8::from(std::array::from_fn::<f64, LANES, _>(|l| col[g[l] as usize]))
        };
        let dx = lane(&pos.x, gi) - lane(&pos.x, gj);
        let dy = lane(&pos.y, gi) - lane(&pos.y, gj);
        let dz = lane(&pos.z, gi) - lane(&pos.z, gj);
        let dx = dx - lx * (dx * ix).round();
        let dy = dy - ly * (dy * iy).round();
        let dz = dz - lz * (dz * iz).round();
        let rsum = lane(radius, gi) + lane(radius, gj);
        let d2 = dx * dx + dy * dy + dz * dz;
        let mut mask = d2.simd_lt(rsum * rsum).to_bitmask();
        while mask != 0 {
            let l = mask.trailing_zeros() as usize;
            out.push((k0 + l) as u32);
            mask &= mask - 1;
        }
        k0 += LANES;
    }
    out.extend(
        (full..end)
            .filter(|&k| touches(nl, pos, radius, dom, k))
            .map(|k| k as u32),
    );
}

/// The contact law for one touching pair `k` (scalar reference).
#[inline(always)]
fn pair_force<const FRICTION: bool, const DAMPING: bool>(
    v: &PairView,
    nl: &NeighborList,
    hist: &HistoryCols,
    k: usize,
) -> PairOut {
    let (i, j) = (nl.i[k] as usize, nl.j[k] as usize);
    let (pos, vel, omega) = (v.pos, v.vel, v.omega);
    let d = v.domain.min_image([
        pos.x[i] - pos.x[j],
        pos.y[i] - pos.y[j],
        pos.z[i] - pos.z[j],
    ]);
    let (ri, rj) = (v.radius[i], v.radius[j]);
    let rsum = ri + rj;
    let dist = dot(d, d).sqrt();
    let n = store::scale(d, 1.0 / dist);
    let overlap = rsum - dist;
    // Contact point on the plane of the overlap lens, arms from each centre.
    let ai = ri - 0.5 * overlap;
    let aj = rj - 0.5 * overlap;
    let mut vrel = [
        vel.x[i] - vel.x[j],
        vel.y[i] - vel.y[j],
        vel.z[i] - vel.z[j],
    ];
    if v.rotation {
        let wsum = [
            ai * omega.x[i] + aj * omega.x[j],
            ai * omega.y[i] + aj * omega.y[j],
            ai * omega.z[i] + aj * omega.z[j],
        ];
        vrel = store::sub(vrel, cross(wsum, n));
    }
    let (mi, mj) = (v.mass[i], v.mass[j]);
    let inp = ContactInput {
        n,
        overlap,
        r_eff: ri * rj / rsum,
        m_eff: mi * mj / (mi + mj),
        vrel,
        dt: v.dt,
    };
    let coeffs = v.table.get(v.material[i], v.material[j]);
    let out = hertz_mindlin::<FRICTION, DAMPING>(coeffs, &inp, hist.get(k));
    let f = out.force;
    let (torque_i, torque_j) = if FRICTION && v.rotation {
        // Torque about each centre: (contact point − centre) × force.
        let nxf = cross(n, f);
        (store::scale(nxf, -ai), store::scale(nxf, -aj))
    } else {
        ([0.0; 3], [0.0; 3])
    };
    PairOut {
        force: f,
        torque_i,
        torque_j,
        history: out.history,
        point: [
            pos.x[i] - ai * n[0],
            pos.y[i] - ai * n[1],
            pos.z[i] - ai * n[2],
        ],
        branch: d,
        overlap_ratio: overlap / ri.min(rj),
        elastic_energy: out.elastic_energy,
        damping_power_n: out.damping_power_n,
        damping_power_t: out.damping_power_t,
        slip_energy: out.slip_energy,
        stiffness_energy: out.stiffness_energy,
    }
}

/// Pass 2: the law for every touching pair, `out[c]` for `touching[c]`.
pub fn forces<const FRICTION: bool, const DAMPING: bool>(
    v: &PairView,
    nl: &NeighborList,
    hist: &HistoryCols,
    touching: &[u32],
    out: &mut Vec<PairOut>,
) {
    out.resize(touching.len(), PairOut::default());
    if touching.len() < v.parallel_min {
        for (o, &k) in out.iter_mut().zip(touching) {
            *o = pair_force::<FRICTION, DAMPING>(v, nl, hist, k as usize);
        }
    } else {
        out.par_chunks_mut(CHUNK)
            .zip(touching.par_chunks(CHUNK))
            .for_each(|(o, t)| {
                for (oo, &k) in o.iter_mut().zip(t) {
                    *oo = pair_force::<FRICTION, DAMPING>(v, nl, hist, k as usize);
                }
            });
    }
}
