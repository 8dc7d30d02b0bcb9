//! The pair loop, in three passes, so that threads and SIMD lanes never change the
//! result:
//! 1. **filter** — a distance test over all neighbour pairs writes the compact list of
//!    touching pairs (most candidate pairs do not touch: ~6 % in the collisional seed
//!    cell, PERFORMANCE-NOTES);
//! 2. **force** — the contact law (paper Eq. 1–3) for each touching pair, written to its
//!    own lane of a block of the output: independent per pair, so it runs in parallel
//!    chunks, [`LANES`] pairs at a time (gathered once, the law evaluated on lanes, each
//!    result field stored with one vector store), the tail through the scalar path;
//! 3. **scatter** ([`crate::engine::kernel::scatter`]) — forces and torques added to the particles with
//!    every particle's sum in pair order, and the energy sums serially in pair order, so
//!    every floating-point sum has one order whatever the thread count.
//!
//! Both SIMD passes evaluate, lane for lane, the arithmetic of the scalar reference (the
//! law is written once over [`crate::engine::real::Real`]); `simd = false` forces the reference,
//! and `tests/simd_parity.rs` holds the two bitwise. Passes run on the caller's rayon pool
//! when there is enough work; the result is bitwise identical to running them serially.

pub mod scatter;

use rayon::prelude::*;

use crate::engine::contact::hertz_mindlin::ShearState;
use crate::engine::contact::hertz_mindlin::{law, ContactInput, LawCoeffs};
use crate::engine::contact::material::{PairCoeffs, PairTable};
use crate::engine::domain::Domain;
use crate::engine::history::HistoryCols;
use crate::engine::neighbor::NeighborList;
use crate::engine::real::{cross, dot, gather, scale, sub, Real, SimdReal, LANES, V3};
use crate::engine::store::Vec3Cols;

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
    use crate::engine::real::SimdReal as f64x8;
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
        let gi: &[u32; LANES] = nl.i[k0..k0 + LANES].try_into().expect("lanes");
        let gj: &[u32; LANES] = nl.j[k0..k0 + LANES].try_into().expect("lanes");
        let lane = |col: &[f64], g: &[u32; LANES]| -> f64x8 { gather(col, g) };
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

/// What the law reads of one touching pair (or of a lane of pairs), gathered from the
/// particle columns and the pair's history.
#[derive(Clone, Copy, Debug)]
struct PairIn<R: Real> {
    pos_i: V3<R>,
    pos_j: V3<R>,
    vel_i: V3<R>,
    vel_j: V3<R>,
    omega_i: V3<R>,
    omega_j: V3<R>,
    r_i: R,
    r_j: R,
    m_i: R,
    m_j: R,
    old: ShearState<R>,
    coeffs: LawCoeffs<R>,
}

/// The law's result for one touching pair (`R = f64`) or a block of [`LANES`] of them
/// (`R = SimdReal`, the force pass's output record [`PairOut`]): what the scatter needs.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairResult<R: Real> {
    pub force: V3<R>,
    pub torque_i: V3<R>,
    pub torque_j: V3<R>,
    pub history: ShearState<R>,
    pub point: V3<R>,
    pub branch: V3<R>,
    pub overlap_ratio: R,
    pub elastic_energy: R,
    pub damping_power_n: R,
    pub damping_power_t: R,
    pub slip_energy: R,
    pub stiffness_energy: R,
}

/// The force pass's output: touching pair `c` is lane `c % LANES` of block `c / LANES`.
/// Field-major, so the SIMD path writes each field with one vector store and every field
/// of a block is one 64-byte cache line: fields a step does not need (torques without
/// rotation, history without friction, contact points unless recording) are never
/// touched.
pub type PairOut = PairResult<SimdReal>;

/// Which fields of [`PairOut`] the force pass writes.
#[derive(Clone, Copy, Debug)]
struct Writes {
    torques: bool,
    history: bool,
    geometry: bool,
}

/// Contact geometry and kinematics of a pair, then the law (paper Eq. 1–3): one formula
/// for the scalar path and the SIMD lanes.
#[inline(always)]
fn pair_law<R: Real, const FRICTION: bool, const DAMPING: bool>(
    p: &PairIn<R>,
    image: &(V3<R>, V3<R>),
    dt: R,
    rotation: bool,
) -> PairResult<R> {
    let (len, inv) = image;
    let d = sub(p.pos_i, p.pos_j);
    // Minimum image, as `Domain::min_image`.
    let d = [
        d[0] - len[0] * (d[0] * inv[0]).round(),
        d[1] - len[1] * (d[1] * inv[1]).round(),
        d[2] - len[2] * (d[2] * inv[2]).round(),
    ];
    let (ri, rj) = (p.r_i, p.r_j);
    let rsum = ri + rj;
    let dist = dot(d, d).sqrt();
    let n = scale(d, R::splat(1.0) / dist);
    let overlap = rsum - dist;
    // Contact point on the plane of the overlap lens, arms from each centre.
    let half = R::splat(0.5);
    let ai = ri - half * overlap;
    let aj = rj - half * overlap;
    let mut vrel = sub(p.vel_i, p.vel_j);
    if rotation {
        let wsum = [
            ai * p.omega_i[0] + aj * p.omega_j[0],
            ai * p.omega_i[1] + aj * p.omega_j[1],
            ai * p.omega_i[2] + aj * p.omega_j[2],
        ];
        vrel = sub(vrel, cross(wsum, n));
    }
    let (mi, mj) = (p.m_i, p.m_j);
    let inp = ContactInput {
        n,
        overlap,
        r_eff: ri * rj / rsum,
        m_eff: mi * mj / (mi + mj),
        vrel,
        dt,
    };
    let out = law::<R, FRICTION, DAMPING>(&p.coeffs, &inp, p.old);
    let f = out.force;
    let zero = [R::splat(0.0); 3];
    let (torque_i, torque_j) = if FRICTION && rotation {
        // Torque about each centre: (contact point − centre) × force.
        let nxf = cross(n, f);
        (scale(nxf, -ai), scale(nxf, -aj))
    } else {
        (zero, zero)
    };
    PairResult {
        force: f,
        torque_i,
        torque_j,
        history: out.history,
        point: sub(p.pos_i, scale(n, ai)),
        branch: d,
        overlap_ratio: overlap / ri.min(rj),
        elastic_energy: out.elastic_energy,
        damping_power_n: out.damping_power_n,
        damping_power_t: out.damping_power_t,
        slip_energy: out.slip_energy,
        stiffness_energy: out.stiffness_energy,
    }
}

/// Last step's history of the touching pairs: pair `c` of the pass finds its state at
/// `src[c]` of the compact columns `cols` (whose last entry is zero, for new contacts).
/// Without friction `src` is empty and nothing is read.
#[derive(Clone, Copy, Debug)]
pub struct OldHistory<'a> {
    pub cols: &'a HistoryCols,
    pub src: &'a [u32],
}

/// Gather the inputs of the pair of particles `(i, j)` (scalar); its old history at `src`
/// of `hist`.
#[inline(always)]
fn gather_one<const FRICTION: bool>(
    v: &PairView,
    hist: &HistoryCols,
    src: u32,
    (i, j): (usize, usize),
) -> PairIn<f64> {
    PairIn {
        pos_i: v.pos.get(i),
        pos_j: v.pos.get(j),
        vel_i: v.vel.get(i),
        vel_j: v.vel.get(j),
        omega_i: v.omega.get(i),
        omega_j: v.omega.get(j),
        r_i: v.radius[i],
        r_j: v.radius[j],
        m_i: v.mass[i],
        m_j: v.mass[j],
        old: if FRICTION {
            hist.get(src as usize)
        } else {
            ShearState::default()
        },
        coeffs: LawCoeffs::splat(v.table.get(v.material[i], v.material[j])),
    }
}

/// Gather the inputs of the `LANES` pairs of particles `(gi[l], gj[l])` into lanes, once
/// per block (see [`gather`]).
#[inline(always)]
fn gather_lanes<const FRICTION: bool>(
    v: &PairView,
    hist: &HistoryCols,
    src: &[u32],
    gi: &[u32; LANES],
    gj: &[u32; LANES],
    uniform: Option<&LawCoeffs<SimdReal>>,
) -> PairIn<SimdReal> {
    let lane = gather;
    let lane3 = |c: &Vec3Cols, g: &[u32; LANES]| [lane(&c.x, g), lane(&c.y, g), lane(&c.z, g)];
    let coeffs = match uniform {
        Some(c) => *c,
        None => {
            let per: [&PairCoeffs; LANES] = std::array::from_fn(|l| {
                let (i, j) = (gi[l] as usize, gj[l] as usize);
                v.table.get(v.material[i], v.material[j])
            });
            let f = |get: fn(&PairCoeffs) -> f64| {
                SimdReal::from(std::array::from_fn::<f64, LANES, _>(|l| get(per[l])))
            };
            LawCoeffs {
                k_hertz: f(|c| c.k_hertz),
                kt_coef: f(|c| c.kt_coef),
                mu: f(|c| c.mu),
                gamma_n: f(|c| c.gamma_n),
                gamma_t: f(|c| c.gamma_t),
            }
        }
    };
    PairIn {
        pos_i: lane3(v.pos, gi),
        pos_j: lane3(v.pos, gj),
        vel_i: lane3(v.vel, gi),
        vel_j: lane3(v.vel, gj),
        omega_i: lane3(v.omega, gi),
        omega_j: lane3(v.omega, gj),
        r_i: lane(v.radius, gi),
        r_j: lane(v.radius, gj),
        m_i: lane(v.mass, gi),
        m_j: lane(v.mass, gj),
        old: if FRICTION {
            let gs: &[u32; LANES] = src.try_into().expect("lanes");
            ShearState {
                shear: lane3(&hist.shear, gs),
                ks: lane(&hist.ks, gs),
            }
        } else {
            ShearState::default()
        },
        coeffs,
    }
}

/// Store a block's results (the fields `w` asks for).
#[inline(always)]
fn store_block(o: &mut PairOut, r: &PairResult<SimdReal>, w: Writes) {
    o.force = r.force;
    if w.torques {
        o.torque_i = r.torque_i;
        o.torque_j = r.torque_j;
    }
    if w.history {
        o.history = r.history;
    }
    if w.geometry {
        o.point = r.point;
        o.branch = r.branch;
    }
    o.overlap_ratio = r.overlap_ratio;
    o.elastic_energy = r.elastic_energy;
    o.damping_power_n = r.damping_power_n;
    o.damping_power_t = r.damping_power_t;
    o.slip_energy = r.slip_energy;
    o.stiffness_energy = r.stiffness_energy;
}

/// Store one pair's results in lane `l` of block `o`.
#[inline(always)]
fn store_lane(o: &mut PairOut, l: usize, r: &PairResult<f64>, w: Writes) {
    let put = |x: &mut SimdReal, v: f64| x.as_mut_array()[l] = v;
    let put3 = |x: &mut V3<SimdReal>, v: V3<f64>| {
        for c in 0..3 {
            x[c].as_mut_array()[l] = v[c];
        }
    };
    put3(&mut o.force, r.force);
    if w.torques {
        put3(&mut o.torque_i, r.torque_i);
        put3(&mut o.torque_j, r.torque_j);
    }
    if w.history {
        put3(&mut o.history.shear, r.history.shear);
        put(&mut o.history.ks, r.history.ks);
    }
    if w.geometry {
        put3(&mut o.point, r.point);
        put3(&mut o.branch, r.branch);
    }
    put(&mut o.overlap_ratio, r.overlap_ratio);
    put(&mut o.elastic_energy, r.elastic_energy);
    put(&mut o.damping_power_n, r.damping_power_n);
    put(&mut o.damping_power_t, r.damping_power_t);
    put(&mut o.slip_energy, r.slip_energy);
    put(&mut o.stiffness_energy, r.stiffness_energy);
}

/// Pass 2 over one run of touching pairs (`touching.len() <= out.len() * LANES`), SIMD
/// blocks of `LANES` then the scalar path for the tail, or the scalar path throughout;
/// `ends[c]` gets the particles of `touching[c]`.
#[allow(clippy::too_many_arguments)]
fn forces_range<const FRICTION: bool, const DAMPING: bool>(
    v: &PairView,
    nl: &NeighborList,
    hist: &HistoryCols,
    src: &[u32],
    touching: &[u32],
    out: &mut [PairOut],
    ends: &mut [[u32; 2]],
    simd: bool,
    w: Writes,
) {
    for (e, &k) in ends.iter_mut().zip(touching) {
        *e = [nl.i[k as usize], nl.j[k as usize]];
    }
    let (len, inv) = v.domain.image_lengths();
    let full = if simd { touching.len() / LANES } else { 0 };
    if full > 0 {
        let image = (len.map(SimdReal::splat), inv.map(SimdReal::splat));
        let dt = SimdReal::splat(v.dt);
        // One material pair (the usual case): the coefficients are the same in every lane.
        let uniform = (v.table.len() == 1).then(|| LawCoeffs::splat(v.table.get(0, 0)));
        for (b, (o, e)) in out.iter_mut().zip(ends.chunks_exact(LANES)).enumerate() {
            let gi: [u32; LANES] = std::array::from_fn(|l| e[l][0]);
            let gj: [u32; LANES] = std::array::from_fn(|l| e[l][1]);
            let s = if FRICTION {
                &src[b * LANES..(b + 1) * LANES]
            } else {
                &[]
            };
            let p = gather_lanes::<FRICTION>(v, hist, s, &gi, &gj, uniform.as_ref());
            let r = pair_law::<SimdReal, FRICTION, DAMPING>(&p, &image, dt, v.rotation);
            store_block(o, &r, w);
        }
    }
    for (c, e) in ends.iter().enumerate().skip(full * LANES) {
        let s = if FRICTION { src[c] } else { 0 };
        let p = gather_one::<FRICTION>(v, hist, s, (e[0] as usize, e[1] as usize));
        let r = pair_law::<f64, FRICTION, DAMPING>(&p, &(len, inv), v.dt, v.rotation);
        store_lane(&mut out[c / LANES], c % LANES, &r, w);
    }
}

/// The force pass's output for touching pair `c`: lane `c % LANES` of `blocks[c / LANES]`,
/// and its particles `ends[c]` (so the scatter need not look them up in the list again).
#[derive(Clone, Debug, Default)]
pub struct ForceOut {
    pub blocks: Vec<PairOut>,
    pub ends: Vec<[u32; 2]>,
}

/// Pass 2: the law for every touching pair, in `out` (see [`ForceOut`]); SIMD lanes when
/// `simd`, else the scalar reference (the same bits). `record` asks for the contact points
/// and branch vectors too.
pub fn forces<const FRICTION: bool, const DAMPING: bool>(
    v: &PairView,
    nl: &NeighborList,
    old: OldHistory,
    touching: &[u32],
    simd: bool,
    record: bool,
    out: &mut ForceOut,
) {
    let w = Writes {
        torques: FRICTION && v.rotation,
        history: FRICTION,
        geometry: record,
    };
    let (blocks, ends) = (&mut out.blocks, &mut out.ends);
    blocks.resize(touching.len().div_ceil(LANES), PairOut::default());
    ends.resize(touching.len(), [0; 2]);
    let hist = old.cols;
    if touching.len() < v.parallel_min {
        forces_range::<FRICTION, DAMPING>(v, nl, hist, old.src, touching, blocks, ends, simd, w);
    } else {
        blocks
            .par_chunks_mut(CHUNK / LANES)
            .zip(ends.par_chunks_mut(CHUNK))
            .zip(touching.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(c, ((o, e), t))| {
                let src = if FRICTION {
                    &old.src[c * CHUNK..c * CHUNK + t.len()]
                } else {
                    &[]
                };
                forces_range::<FRICTION, DAMPING>(v, nl, hist, src, t, o, e, simd, w)
            });
    }
}

/// The histories the force pass wrote for its `n` touching pairs, as compact columns
/// in pair order, plus the zero entry for pairs without history (see [`OldHistory`]).
pub fn collect_history(out: &[PairOut], n: usize, cols: &mut HistoryCols) {
    let col = |get: &dyn Fn(&PairOut) -> &SimdReal, dst: &mut Vec<f64>| {
        dst.clear();
        dst.extend(out.iter().flat_map(|o| get(o).to_array()).take(n));
        dst.push(0.0);
    };
    col(&|o| &o.history.shear[0], &mut cols.shear.x);
    col(&|o| &o.history.shear[1], &mut cols.shear.y);
    col(&|o| &o.history.shear[2], &mut cols.shear.z);
    col(&|o| &o.history.ks, &mut cols.ks);
}

/// Lane `l` of `x`.
#[inline(always)]
pub fn lane(x: &SimdReal, l: usize) -> f64 {
    x.as_array()[l]
}

/// Lane `l` of each component of `x`.
#[inline(always)]
pub fn lane3(x: &V3<SimdReal>, l: usize) -> [f64; 3] {
    [x[0].as_array()[l], x[1].as_array()[l], x[2].as_array()[l]]
}
