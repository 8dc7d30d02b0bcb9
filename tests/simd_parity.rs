//! The SIMD kernels against the scalar reference.
//!
//! Contract: bitwise, no tolerance. The SIMD filter and the SIMD force pass evaluate the
//! contact law written once (`contact::hertz_mindlin::law`, generic over `f64` and the
//! lane type) with only IEEE-exact operations in the same order and every branch of the
//! law a select on a mask computed the same way, so a lane gives the scalar bits:
//! 1. the touching lists, and the neighbour lists (candidate test in lanes), are equal on
//!    random polydisperse packings, periodic and open, including a list length that is
//!    not a multiple of the lane count, serially and in parallel;
//! 2. the force pass alone, on a random packing with two materials (coefficients gathered
//!    per lane), random velocities, spins and stored shear forces, gives the same output
//!    record in every field, for every set of the model's parts the step can pick
//!    (`PairSwitches::all`: friction, damping, rotation and the ledger's energy terms, each
//!    on or off, 16 sets), serial and in parallel chunks (tails inside chunks), with the
//!    law in f64 and in f32 lanes (`mixed`, against its scalar reference `F32`);
//! 3. whole runs of the sheared seed cell in its steady states (the `seed-collisional`
//!    and `seed-dense` bench scenes: friction, damping and rotation on, sliding and
//!    sticking contacts, neighbour rebuilds with Morton reorder) end in the same
//!    positions, velocities, spins, forces, torques, contact history and energy ledger.

mod common;
use common::{random_packing, state_hash};

use bagnold::engine::contact::material::{Material, PairTable};
use bagnold::engine::domain::Domain;
use bagnold::engine::history::HistoryCols;
use bagnold::engine::kernel::parts::PairSwitches;
use bagnold::engine::kernel::{filter, forces, PairForces, PairResult, PairView};
use bagnold::engine::neighbor::NeighborList;
use bagnold::engine::real::SimdReal;
use bagnold::engine::rng::Rng;

#[test]
fn touching_lists_are_identical() {
    for (seed, n, periodic) in [
        (1, 1500, [true, true, true]),
        (2, 1501, [true, true, false]),
        (3, 777, [false, false, false]),
    ] {
        let l = 0.3;
        let p = random_packing(n, l, seed);
        let dom = Domain::new([0.0; 3], [l; 3], periodic).unwrap();
        let mut nl = NeighborList::new(0.006);
        nl.build::<f64>(
            &p.hot().pos,
            &p.cold().radius,
            &p.cold().kind,
            &dom,
            usize::MAX,
        )
        .unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        filter::<f64>(
            &nl,
            &p.hot().pos,
            &p.cold().radius,
            &dom,
            usize::MAX,
            &mut a,
        );
        filter::<SimdReal>(
            &nl,
            &p.hot().pos,
            &p.cold().radius,
            &dom,
            usize::MAX,
            &mut b,
        );
        assert!(!a.is_empty());
        assert_eq!(a, b, "seed {seed}");
        // The parallel chunked path (chunks of 1024 pairs, tails inside each chunk).
        filter::<SimdReal>(&nl, &p.hot().pos, &p.cold().radius, &dom, 1, &mut b);
        assert_eq!(a, b, "seed {seed}, parallel chunks");
        // The neighbour build's candidate test in lanes, serial and in parallel ranges.
        for (parallel_min, simd) in [(usize::MAX, true), (1, true), (1, false)] {
            let mut other = NeighborList::new(0.006);
            let (pos, r, kind) = (&p.hot().pos, &p.cold().radius, &p.cold().kind);
            if simd {
                other.build::<SimdReal>(pos, r, kind, &dom, parallel_min)
            } else {
                other.build::<f64>(pos, r, kind, &dom, parallel_min)
            }
            .unwrap();
            assert_eq!((&other.i, &other.j), (&nl.i, &nl.j), "seed {seed}, build");
        }
    }
}

/// Every lane of every field of the force pass's output, as bits.
fn out_bits(out: &[PairResult<SimdReal>]) -> Vec<u64> {
    let mut v = Vec::new();
    for o in out {
        let mut put = |x: &SimdReal| v.extend(x.to_array().map(f64::to_bits));
        for a in [
            &o.force,
            &o.torque_i,
            &o.torque_j,
            &o.history.shear,
            &o.history.damping,
        ] {
            a.iter().for_each(&mut put);
        }
        for x in [
            &o.history.ks,
            &o.overlap_ratio,
            &o.elastic_energy,
            &o.damping_power_n,
            &o.damping_power_t,
            &o.slip_energy,
            &o.stiffness_energy,
        ] {
            put(x);
        }
    }
    v
}

fn force_pass(
    parts: PairSwitches,
    view: &PairView,
    nl: &NeighborList,
    (hist, src): (&HistoryCols, &[u32]),
    touching: &[u32],
    simd: bool,
    mixed: bool,
) -> Vec<u64> {
    let mut out = PairForces::default();
    // Without a history (friction, or the ledger's dashpot forces) the pass reads no
    // history sources.
    let keeps = parts.friction || (parts.ledger && parts.damping);
    let src = if keeps { src } else { &[] };
    bagnold::with_pair_parts!(parts, P => match (simd, mixed) {
        (true, false) => forces::<SimdReal, P, false>(view, nl, hist, src, touching, &mut out),
        (false, false) => forces::<f64, P, false>(view, nl, hist, src, touching, &mut out),
        (true, true) => forces::<SimdReal, P, true>(view, nl, hist, src, touching, &mut out),
        (false, true) => forces::<f64, P, true>(view, nl, hist, src, touching, &mut out),
    });
    let mut bits = out_bits(&out.blocks);
    bits.extend(out.ends.iter().flatten().map(|&e| e as u64));
    bits
}

#[test]
fn force_pass_matches_scalar_bitwise() {
    let l = 0.3;
    let mut p = random_packing(2003, l, 7);
    let mut rng = Rng::new(11);
    let n = p.len();
    let material: Vec<u16> = (0..n).map(|i| (i % 3 == 0) as u16).collect();
    for col in {
        let h = p.hot_mut();
        [&mut h.vel, &mut h.omega]
    } {
        for c in col.cols_mut() {
            for x in c.iter_mut() {
                *x = rng.range(-5.0, 5.0);
            }
        }
    }
    let soft = Material {
        young_pa: 1e8,
        friction: 0.3,
        ..Material::seed_polystyrene()
    };
    let table = PairTable::new(&[Material::seed_polystyrene(), soft]).unwrap();
    let dom = Domain::new([0.0; 3], [l; 3], [true, true, false]).unwrap();
    let mut nl = NeighborList::new(0.006);
    nl.build::<f64>(
        &p.hot().pos,
        &p.cold().radius,
        &p.cold().kind,
        &dom,
        usize::MAX,
    )
    .unwrap();
    let mut touching = Vec::new();
    filter::<f64>(
        &nl,
        &p.hot().pos,
        &p.cold().radius,
        &dom,
        usize::MAX,
        &mut touching,
    );
    // A tail that does not fill a block of lanes.
    touching.truncate(touching.len() / 8 * 8 - 3);
    let nt = touching.len();
    assert!(nt > 3 * 1024, "{nt} touching pairs");
    // Stored shear forces from tiny (sticking) to huge (sliding), some pairs new.
    let mut cols = HistoryCols::zeros(nt + 1);
    for c in 0..nt {
        let mag = 10f64.powf(rng.range(-6.0, 3.0));
        cols.shear.set(
            c,
            [
                rng.range(-mag, mag),
                rng.range(-mag, mag),
                rng.range(-mag, mag),
            ],
        );
        cols.ks[c] = if c % 5 == 0 { 0.0 } else { rng.range(1e3, 1e5) };
        // The ledger's last dashpot forces (zero for a new contact).
        let d = if c % 5 == 0 { 0.0 } else { mag };
        cols.set(
            c,
            bagnold::engine::contact::hertz_mindlin::ShearState {
                damping: [rng.range(-d, d), rng.range(-d, d), rng.range(-d, d)],
                ..cols.get(c)
            },
        );
    }
    let src: Vec<u32> = (0..nt as u32)
        .map(|c| if c % 7 == 0 { nt as u32 } else { c })
        .collect();
    let old = (&cols, &src[..]);
    let mut rec = Vec::new();
    bagnold::engine::kernel::fill_records(&p.hot().pos, &p.cold().radius, 1, &mut rec);
    let (mut motion, mut spin) = (Vec::new(), Vec::new());
    let (h, c) = (p.hot(), p.cold());
    bagnold::engine::kernel::fill_motion_records(
        &h.vel,
        Some(&h.omega),
        &c.mass,
        1,
        &mut motion,
        &mut spin,
    );
    for parallel_min in [usize::MAX, 1] {
        let view = PairView {
            rec: &rec,
            motion: &motion,
            spin: &spin,
            material: &material,
            table: &table,
            domain: dom,
            dt: 5e-6,
            parallel_min,
        };
        let mut distinct = std::collections::HashSet::new();
        for parts in PairSwitches::all() {
            let simd = force_pass(parts, &view, &nl, old, &touching, true, false);
            let scalar = force_pass(parts, &view, &nl, old, &touching, false, false);
            assert_eq!(simd, scalar, "{parts:?}, parallel_min {parallel_min}");
            // The law in f32 lanes against its scalar reference (`F32`), and not the
            // f64 law's bits.
            let simd32 = force_pass(parts, &view, &nl, old, &touching, true, true);
            let scalar32 = force_pass(parts, &view, &nl, old, &touching, false, true);
            assert_eq!(
                simd32, scalar32,
                "mixed, {parts:?}, parallel_min {parallel_min}"
            );
            assert_ne!(scalar32, scalar, "mixed ran the f64 law, {parts:?}");
            distinct.insert(scalar);
        }
        // Each set computes something different (a switch that did nothing would leave
        // two sets' outputs equal), but for rotation in the purely elastic law, which
        // reads no relative velocity: 16 sets, 14 outputs.
        assert_eq!(distinct.len(), 14, "parallel_min {parallel_min}");
    }
}

#[test]
fn whole_runs_match_scalar_bitwise() {
    for scene in ["seed-collisional", "seed-dense"] {
        let start = bagnold::shear::bench::prepare(scene).unwrap();
        let run = |simd: bool| {
            let mut cell = start.clone();
            cell.set_simd(simd);
            cell.run(600).unwrap();
            assert!(
                cell.sim().stats().contacts > 100,
                "{scene}: a contact-rich state"
            );
            assert!(
                cell.sim().neighbor_builds() > start.sim().neighbor_builds(),
                "{scene}: rebuilds"
            );
            state_hash(&cell)
        };
        assert_eq!(run(true), run(false), "{scene}");
    }
}
