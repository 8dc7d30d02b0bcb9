//! Pass 2 of the pair loop: the contact law for every touching pair, a block of lanes at
//! a time.

use std::marker::PhantomData;

use rayon::prelude::*;

use super::parts::PairParts;
use super::{PairForces, PairResult, PairView, CHUNK};
use crate::engine::contact::hertz_mindlin::{
    law, ContactInput, ContactOutput, LawCoeffs, ShearState,
};
use crate::engine::contact::material::PairCoeffs;
use crate::engine::domain::Domain;
use crate::engine::history::HistoryCols;
use crate::engine::neighbor::NeighborList;
use crate::engine::real::{cross, dot, scale, sub, Real, SimdReal, LANES, V3};
use crate::engine::simd::Kernel;
use crate::engine::store::Vec3Cols;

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

/// Where two spheres touch: the branch vector `d` = x_i − x_j (minimum image), the unit
/// normal `n` along it, the overlap, and the arms `ai`, `aj` from each centre to the
/// contact point on the plane of the overlap lens.
#[derive(Clone, Copy, Debug)]
pub struct Geometry<R: Real> {
    pub d: V3<R>,
    pub n: V3<R>,
    pub overlap: R,
    pub ai: R,
    pub aj: R,
}

impl<R: Real> Geometry<R> {
    /// The contact point, x_i − a_i n.
    #[inline(always)]
    pub fn point(&self, pos_i: V3<R>) -> V3<R> {
        sub(pos_i, scale(self.n, self.ai))
    }
}

/// The contact geometry of spheres at `pos_i`, `pos_j` of radii `ri`, `rj`: one formula
/// for the law's lanes and for the contact records (the same bits from either).
#[inline(always)]
pub fn geometry<R: Real>(dom: &Domain, pos_i: V3<R>, pos_j: V3<R>, ri: R, rj: R) -> Geometry<R> {
    let d = dom.min_image(sub(pos_i, pos_j));
    let rsum = ri + rj;
    let dist = dot(d, d).sqrt();
    let n = scale(d, R::splat(1.0) / dist);
    let overlap = rsum - dist;
    let half = R::splat(0.5);
    Geometry {
        d,
        n,
        overlap,
        ai: ri - half * overlap,
        aj: rj - half * overlap,
    }
}

#[inline(always)]
fn narrow3<R: Real>(a: V3<R>) -> V3<R::Narrow> {
    [a[0].narrow(), a[1].narrow(), a[2].narrow()]
}

#[inline(always)]
fn widen3<R: Real>(a: V3<R::Narrow>) -> V3<R> {
    [R::widen(a[0]), R::widen(a[1]), R::widen(a[2])]
}

/// The law (paper Eq. 1–3) in the f32 lanes of `R` (`time.precision = "mixed"`, see
/// [`Precision`](crate::engine::sim::Precision)): inputs rounded to f32, the results the
/// step reads widened back (exactly) to f64.
#[inline(always)]
fn mixed_law<R: Real, P: PairParts>(
    c: &LawCoeffs<R>,
    inp: &ContactInput<R>,
    old: &ShearState<R>,
) -> ContactOutput<R> {
    let c32 = LawCoeffs {
        k_hertz: c.k_hertz.narrow(),
        kt_coef: c.kt_coef.narrow(),
        mu: c.mu.narrow(),
        gamma_n: c.gamma_n.narrow(),
        gamma_t: c.gamma_t.narrow(),
    };
    let inp32 = ContactInput {
        n: narrow3(inp.n),
        overlap: inp.overlap.narrow(),
        r_eff: inp.r_eff.narrow(),
        m_eff: inp.m_eff.narrow(),
        vrel: narrow3(inp.vrel),
        dt: inp.dt.narrow(),
    };
    let old32 = ShearState {
        shear: narrow3(old.shear),
        ks: old.ks.narrow(),
        damping: narrow3(old.damping),
    };
    let o = law::<R::Narrow, P>(&c32, &inp32, old32);
    let w = R::widen;
    ContactOutput {
        force: widen3::<R>(o.force),
        history: ShearState {
            shear: widen3::<R>(o.history.shear),
            ks: w(o.history.ks),
            damping: widen3::<R>(o.history.damping),
        },
        fn_elastic: w(o.fn_elastic),
        fn_total: w(o.fn_total),
        // Not read by the pass.
        sliding: Default::default(),
        damping_power_n: w(o.damping_power_n),
        damping_power_t: w(o.damping_power_t),
        slip_energy: w(o.slip_energy),
        elastic_energy: w(o.elastic_energy),
        stiffness_energy: w(o.stiffness_energy),
    }
}

/// Contact geometry and kinematics of a pair, then the law (paper Eq. 1–3): one formula
/// for the scalar path and the SIMD lanes, with the parts `P` compiled in; `MIXED`: the
/// law in f32 lanes ([`mixed_law`]), the geometry, kinematics and torques still f64.
#[inline(always)]
fn pair_law<R: Real, P: PairParts, const MIXED: bool>(
    p: &PairIn<R>,
    v: &PairView,
) -> PairResult<R> {
    let (ri, rj) = (p.r_i, p.r_j);
    let Geometry {
        n, overlap, ai, aj, ..
    } = geometry(&v.domain, p.pos_i, p.pos_j, ri, rj);
    let mut vrel = sub(p.vel_i, p.vel_j);
    if P::ROTATION {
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
        r_eff: ri * rj / (ri + rj),
        m_eff: mi * mj / (mi + mj),
        vrel,
        dt: R::splat(v.dt),
    };
    let out = if MIXED {
        mixed_law::<R, P>(&p.coeffs, &inp, &p.old)
    } else {
        law::<R, P>(&p.coeffs, &inp, p.old)
    };
    let f = out.force;
    let zero = [R::splat(0.0); 3];
    let (torque_i, torque_j) = if P::FRICTION && P::ROTATION {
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
        overlap_ratio: overlap / ri.min(rj),
        elastic_energy: out.elastic_energy,
        damping_power_n: out.damping_power_n,
        damping_power_t: out.damping_power_t,
        slip_energy: out.slip_energy,
        stiffness_energy: out.stiffness_energy,
    }
}

/// Lane `l` of each component is `c[g[l]]`. A function, not a closure: a closure is a
/// function of its own, compiled without the SIMD path's target features.
#[inline(always)]
fn lane3<R: Real>(c: &Vec3Cols, g: &[u32]) -> V3<R> {
    [R::gather(&c.x, g), R::gather(&c.y, g), R::gather(&c.z, g)]
}

/// Load the inputs of the `R::WIDTH` pairs of particles `(gi[l], gj[l])` into lanes, once
/// per block: the particles from their records ([`Real::gather4`] of `v.rec`, `v.motion`
/// and, with rotation, `v.spin`), their old histories gathered at `src` of `hist` (unread
/// without one: the shear state with friction, the dashpot forces when the parts keep
/// them).
/// `uniform`: the coefficients when every pair has the same (one material).
#[inline(always)]
fn gather_pairs<R: Real, P: PairParts>(
    v: &PairView,
    hist: &HistoryCols,
    src: &[u32],
    (gi, gj): (&[u32], &[u32]),
    uniform: Option<&LawCoeffs<R>>,
) -> PairIn<R> {
    let lane = R::gather;
    let coeffs = match uniform {
        Some(c) => *c,
        None => {
            let pair = |l: usize| {
                let (i, j) = (gi[l] as usize, gj[l] as usize);
                v.table.get(v.material[i], v.material[j])
            };
            let mut per: [&PairCoeffs; LANES] = [pair(0); LANES];
            for (l, c) in per.iter_mut().enumerate().take(R::WIDTH).skip(1) {
                *c = pair(l);
            }
            LawCoeffs {
                k_hertz: R::from_fn(|l| per[l].k_hertz),
                kt_coef: R::from_fn(|l| per[l].kt_coef),
                mu: R::from_fn(|l| per[l].mu),
                gamma_n: R::from_fn(|l| per[l].gamma_n),
                gamma_t: R::from_fn(|l| per[l].gamma_t),
            }
        }
    };
    let [xi, yi, zi, r_i] = R::gather4(v.rec, gi);
    let [xj, yj, zj, r_j] = R::gather4(v.rec, gj);
    let [vxi, vyi, vzi, m_i] = R::gather4(v.motion, gi);
    let [vxj, vyj, vzj, m_j] = R::gather4(v.motion, gj);
    // Spins are read only when they enter the law.
    let (omega_i, omega_j) = if P::ROTATION {
        let [wxi, wyi, wzi, _] = R::gather4(v.spin, gi);
        let [wxj, wyj, wzj, _] = R::gather4(v.spin, gj);
        ([wxi, wyi, wzi], [wxj, wyj, wzj])
    } else {
        ([R::splat(0.0); 3], [R::splat(0.0); 3])
    };
    PairIn {
        pos_i: [xi, yi, zi],
        pos_j: [xj, yj, zj],
        vel_i: [vxi, vyi, vzi],
        vel_j: [vxj, vyj, vzj],
        omega_i,
        omega_j,
        r_i,
        r_j,
        m_i,
        m_j,
        old: ShearState {
            shear: if P::FRICTION {
                lane3(&hist.shear, src)
            } else {
                [R::splat(0.0); 3]
            },
            ks: if P::FRICTION {
                lane(&hist.ks, src)
            } else {
                R::splat(0.0)
            },
            damping: if P::DAMPING_HISTORY {
                lane3(&hist.damping, src)
            } else {
                [R::splat(0.0); 3]
            },
        },
        coeffs,
    }
}

/// Store the results `r` into block `o` from lane `l` on: the fields the parts `P`
/// produce and the step reads (torques with friction and rotation, histories with
/// friction, dashpot forces and energies for the ledger).
#[inline(always)]
fn store<R: Real, P: PairParts>(o: &mut PairResult<SimdReal>, l: usize, r: &PairResult<R>) {
    let put3 = |x: &mut V3<SimdReal>, v: V3<R>| {
        for c in 0..3 {
            v[c].store_into(&mut x[c], l);
        }
    };
    put3(&mut o.force, r.force);
    if P::FRICTION && P::ROTATION {
        put3(&mut o.torque_i, r.torque_i);
        put3(&mut o.torque_j, r.torque_j);
    }
    if P::FRICTION {
        put3(&mut o.history.shear, r.history.shear);
        r.history.ks.store_into(&mut o.history.ks, l);
    }
    if P::DAMPING_HISTORY {
        put3(&mut o.history.damping, r.history.damping);
    }
    r.overlap_ratio.store_into(&mut o.overlap_ratio, l);
    if P::LEDGER {
        r.elastic_energy.store_into(&mut o.elastic_energy, l);
        r.damping_power_n.store_into(&mut o.damping_power_n, l);
        r.damping_power_t.store_into(&mut o.damping_power_t, l);
        r.slip_energy.store_into(&mut o.slip_energy, l);
        r.stiffness_energy.store_into(&mut o.stiffness_energy, l);
    }
}

/// The law for the `R::WIDTH` touching pairs of particles `ends` (their old histories
/// at `src`, empty without history), into block `o` from lane `l` on.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn law_block<R: Real, P: PairParts, const MIXED: bool>(
    v: &PairView,
    hist: &HistoryCols,
    ends: &[[u32; 2]],
    src: &[u32],
    uniform: Option<&LawCoeffs<R>>,
    o: &mut PairResult<SimdReal>,
    l: usize,
) {
    let mut gi = [0u32; LANES];
    let mut gj = [0u32; LANES];
    for (k, e) in ends.iter().enumerate().take(R::WIDTH) {
        [gi[k], gj[k]] = *e;
    }
    let g = (&gi[..R::WIDTH], &gj[..R::WIDTH]);
    let p = gather_pairs::<R, P>(v, hist, src, g, uniform);
    let r = pair_law::<R, P, MIXED>(&p, v);
    store::<R, P>(o, l, &r);
}

/// Pass 2 over one run of touching pairs (`touching.len() <= out.len() * LANES`): blocks
/// of `L::WIDTH`, then the tail through `f64`; `ends[c]` gets the particles of
/// `touching[c]`.
#[inline(always)]
fn forces_range<L: Real, P: PairParts, const MIXED: bool>(
    v: &PairView,
    nl: &NeighborList,
    hist: (&HistoryCols, &[u32]),
    touching: &[u32],
    out: &mut [PairResult<SimdReal>],
    ends: &mut [[u32; 2]],
) {
    for (e, &k) in ends.iter_mut().zip(touching) {
        *e = [nl.i[k as usize], nl.j[k as usize]];
    }
    // One material pair (the usual case): the coefficients are the same in every lane.
    let one_material = (v.table.len() == 1).then(|| *v.table.get(0, 0));
    let (hist, src) = hist;
    let full = touching.len() / L::WIDTH * L::WIDTH;
    let lanes = one_material.map(|c| LawCoeffs::<L>::splat(&c));
    let src_of = |c0: usize, n: usize| if P::HISTORY { &src[c0..c0 + n] } else { &[] };
    for (b, e) in ends[..full].chunks_exact(L::WIDTH).enumerate() {
        let c0 = b * L::WIDTH;
        let (o, l) = (&mut out[c0 / LANES], c0 % LANES);
        let s = src_of(c0, L::WIDTH);
        law_block::<L, P, MIXED>(v, hist, e, s, lanes.as_ref(), o, l);
    }
    let one = one_material.map(|c| LawCoeffs::<f64>::splat(&c));
    for c0 in full..touching.len() {
        let (o, l) = (&mut out[c0 / LANES], c0 % LANES);
        let (e, s) = (&ends[c0..c0 + 1], src_of(c0, 1));
        law_block::<f64, P, MIXED>(v, hist, e, s, one.as_ref(), o, l);
    }
}

/// [`forces_range`] as the inner loop each task launches (see [`Real::launch`]).
struct ForcesRange<'a, P: PairParts, const MIXED: bool> {
    v: &'a PairView<'a>,
    nl: &'a NeighborList,
    hist: (&'a HistoryCols, &'a [u32]),
    touching: &'a [u32],
    out: &'a mut [PairResult<SimdReal>],
    ends: &'a mut [[u32; 2]],
    parts: PhantomData<P>,
}

impl<P: PairParts, const MIXED: bool> Kernel for ForcesRange<'_, P, MIXED> {
    type Out = ();
    #[inline(always)]
    fn run<L: Real>(self) {
        let ForcesRange {
            v,
            nl,
            hist,
            touching,
            out,
            ends,
            parts: _,
        } = self;
        forces_range::<L, P, MIXED>(v, nl, hist, touching, out, ends)
    }
}

/// Pass 2: the law for every touching pair, into `out` (see [`PairForces`]), in blocks
/// of `L::WIDTH` lanes (`f64`: the scalar reference; the same bits either way). Pair `c`
/// finds its old history at `src[c]` of `hist` (compact columns whose last entry is zero,
/// for new contacts; `src` is empty without history, `P::HISTORY`). `P` fixes the parts of the model
/// compiled in (see [`super::parts`]): fields of `out` a part that is off would write
/// are left as they were. `MIXED`: the law in f32 lanes (`time.precision = "mixed"`,
/// see [`Precision`](crate::engine::sim::Precision)); the tail's `f64` then runs
/// [`F32`](crate::engine::real::F32), the same bits as a lane.
pub fn forces<L: Real, P: PairParts, const MIXED: bool>(
    v: &PairView,
    nl: &NeighborList,
    hist: &HistoryCols,
    src: &[u32],
    touching: &[u32],
    out: &mut PairForces,
) {
    let (blocks, ends) = (&mut out.blocks, &mut out.ends);
    blocks.resize(touching.len().div_ceil(LANES), PairResult::default());
    ends.resize(touching.len(), [0; 2]);
    if touching.len() < v.parallel_min {
        L::launch(ForcesRange::<P, MIXED> {
            v,
            nl,
            hist: (hist, src),
            touching,
            out: blocks,
            ends,
            parts: PhantomData,
        });
    } else {
        blocks
            .par_chunks_mut(CHUNK / LANES)
            .zip(ends.par_chunks_mut(CHUNK))
            .zip(touching.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(c, ((o, e), t))| {
                let src = if P::HISTORY {
                    &src[c * CHUNK..c * CHUNK + t.len()]
                } else {
                    &[]
                };
                L::launch(ForcesRange::<P, MIXED> {
                    v,
                    nl,
                    hist: (hist, src),
                    touching: t,
                    out: o,
                    ends: e,
                    parts: PhantomData,
                })
            });
    }
}

/// The force pass's two halves apart, for the roofline (`Simulation::roofline`): over the
/// full blocks of `touching`, (1) only the loads (`gather_pairs`: the records and the
/// history's gathers, every input the law reads, summed so none is dropped) and (2) only the law and its stores (`pair_law` and
/// `store` on inputs gathered beforehand into one contiguous array). Each is timed once
/// per launch, then (3) both in one loop, independent of each other; `Out` = (gathers s,
/// law s, both s, a sum to keep).
pub(crate) struct ForceFloors<'a, P: PairParts> {
    pub v: &'a PairView<'a>,
    pub nl: &'a NeighborList,
    pub hist: &'a HistoryCols,
    pub src: &'a [u32],
    pub touching: &'a [u32],
    pub parts: PhantomData<P>,
}

#[inline(always)]
fn s3<R: Real>(a: V3<R>) -> R {
    a[0] + a[1] + a[2]
}

/// Every lane of every input of `p`, added up.
#[inline(always)]
fn sum_in<R: Real>(p: &PairIn<R>) -> R {
    let kin = (s3(p.pos_i) + s3(p.pos_j)) + (s3(p.vel_i) + s3(p.vel_j));
    let spin = s3(p.omega_i) + s3(p.omega_j);
    let body = (p.r_i + p.r_j) + (p.m_i + p.m_j);
    let old = (s3(p.old.shear) + p.old.ks) + s3(p.old.damping);
    (kin + spin) + (body + old)
}

/// The inputs of block `b` of `ends` (a function, not a closure: see `engine::simd`).
#[inline(always)]
fn gathered_block<R: Real, P: PairParts>(
    v: &PairView,
    hist: &HistoryCols,
    src: &[u32],
    ends: &[[u32; 2]],
    b: usize,
    uniform: Option<&LawCoeffs<R>>,
) -> PairIn<R> {
    let w = R::WIDTH;
    let mut gi = [0u32; LANES];
    let mut gj = [0u32; LANES];
    for (k, e) in ends[b * w..(b + 1) * w].iter().enumerate() {
        [gi[k], gj[k]] = *e;
    }
    let s = if P::HISTORY {
        &src[b * w..(b + 1) * w]
    } else {
        &[]
    };
    gather_pairs::<R, P>(v, hist, s, (&gi[..w], &gj[..w]), uniform)
}

impl<P: PairParts> Kernel for ForceFloors<'_, P> {
    type Out = (f64, f64, f64, f64);
    #[inline(always)]
    fn run<L: Real>(self) -> (f64, f64, f64, f64) {
        let ForceFloors {
            v,
            nl,
            hist,
            src,
            touching,
            ..
        } = self;
        let w = L::WIDTH;
        let full = touching.len() / w * w;
        let ends: Vec<[u32; 2]> = touching[..full]
            .iter()
            .map(|&k| [nl.i[k as usize], nl.j[k as usize]])
            .collect();
        let one_material = (v.table.len() == 1).then(|| *v.table.get(0, 0));
        let lanes = one_material.map(|c| LawCoeffs::<L>::splat(&c));
        let blocks = full / w;
        let u = lanes.as_ref();
        let t = std::time::Instant::now();
        let mut acc = L::splat(0.0);
        for b in 0..blocks {
            acc = acc + sum_in(&gathered_block::<L, P>(v, hist, src, &ends, b, u));
        }
        let gathers_s = t.elapsed().as_secs_f64();
        let mut inputs: Vec<PairIn<L>> = Vec::with_capacity(blocks);
        for b in 0..blocks {
            inputs.push(gathered_block::<L, P>(v, hist, src, &ends, b, u));
        }
        let mut out = vec![PairResult::<SimdReal>::default(); full.div_ceil(LANES)];
        let t = std::time::Instant::now();
        for (b, p) in inputs.iter().enumerate() {
            let c0 = b * w;
            let r = pair_law::<L, P, false>(p, v);
            store::<L, P>(&mut out[c0 / LANES], c0 % LANES, &r);
        }
        let law_s = t.elapsed().as_secs_f64();
        // Both halves in one loop, independent of each other: block b's gathers (summed)
        // beside the law on block b's inputs gathered beforehand, so the core may run
        // them side by side; what it sustains doing both.
        let t = std::time::Instant::now();
        for (b, p) in inputs.iter().enumerate() {
            acc = acc + sum_in(&gathered_block::<L, P>(v, hist, src, &ends, b, u));
            let c0 = b * w;
            let r = pair_law::<L, P, false>(p, v);
            store::<L, P>(&mut out[c0 / LANES], c0 % LANES, &r);
        }
        let both_s = t.elapsed().as_secs_f64();
        let kept: f64 = out.iter().map(|o| o.force[0].as_array()[0]).sum();
        let mut sum = 0.0;
        for l in 0..w {
            sum += acc.lane(l);
        }
        (gathers_s, law_s, both_s, sum + kept)
    }
}
