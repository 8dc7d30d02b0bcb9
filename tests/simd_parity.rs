//! The SIMD filter against the scalar reference.
//!
//! Contract: bitwise. `kernel::filter_simd` evaluates the same minimum-image distance
//! test, operation for operation, as `kernel::filter`, so (1) the touching lists are equal
//! on random polydisperse packings, periodic and open, including a list length that is not
//! a multiple of the lane count, and (2) a whole run of the sheared seed cell with the SIMD
//! filter ends in the same state hash as with the scalar one.

use std::collections::hash_map::DefaultHasher;
use std::hash::Hasher;

mod common;
use common::random_packing;

use bagnold::domain::Domain;
use bagnold::kernel::{filter, filter_simd};
use bagnold::neighbor::NeighborList;
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};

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
        nl.build(&p.hot.pos, &p.cold.radius, &p.cold.kind, &dom)
            .unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        filter(&nl, &p.hot.pos, &p.cold.radius, &dom, usize::MAX, &mut a);
        filter_simd(&nl, &p.hot.pos, &p.cold.radius, &dom, usize::MAX, &mut b);
        assert!(!a.is_empty());
        assert_eq!(a, b, "seed {seed}");
        // The parallel chunked path (chunks of 1024 pairs, tails inside each chunk).
        filter_simd(&nl, &p.hot.pos, &p.cold.radius, &dom, 1, &mut b);
        assert_eq!(a, b, "seed {seed}, parallel chunks");
    }
}

fn run_hash(simd: bool) -> u64 {
    let mut cell = ShearCell::new(&ShearCellSpec::seed(0.04, 25_000.0, 30.0)).unwrap();
    cell.sim.config.simd = simd;
    cell.run(3000).unwrap();
    let mut hs = DefaultHasher::new();
    let h = &cell.sim.particles.hot;
    for col in [&h.pos, &h.vel, &h.omega] {
        for c in col.cols() {
            for v in c {
                hs.write_u64(v.to_bits());
            }
        }
    }
    hs.finish()
}

#[test]
fn whole_run_matches_scalar_bitwise() {
    assert_eq!(run_hash(true), run_hash(false));
}
