//! Results do not depend on the thread count.
//!
//! Contract: the sheared seed cell run for 3000 steps gives a bitwise identical final
//! state (positions, velocities, spins, forces and the energy ledger, hashed) on 1 and 2
//! rayon threads with the parallel passes forced on for every size, and the same as
//! with them forced off. Bitwise, no tolerance: the parallel passes write per-pair slots
//! and every sum is taken serially in pair order (`src/kernel.rs`).

use std::collections::hash_map::DefaultHasher;
use std::hash::Hasher;

use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};

fn final_hash(threads: usize, parallel_min: usize) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let spec = ShearCellSpec::seed(0.04, 25_000.0, 30.0);
        let mut cell = ShearCell::new(&spec).unwrap();
        cell.sim.config.parallel_min = parallel_min;
        cell.run(3000).unwrap();
        let mut hs = DefaultHasher::new();
        let h = &cell.sim.particles.hot;
        for col in [&h.pos, &h.vel, &h.omega, &h.force] {
            for c in col.cols() {
                for v in c {
                    hs.write_u64(v.to_bits());
                }
            }
        }
        let l = &cell.sim.ledger;
        for v in [
            l.work_in,
            l.damping_normal,
            l.damping_tangential,
            l.friction_slip,
        ] {
            hs.write_u64(v.to_bits());
        }
        assert!(cell.sim.stats.contacts > 0);
        hs.finish()
    })
}

#[test]
fn same_state_on_one_and_two_threads() {
    let serial = final_hash(1, usize::MAX);
    assert_eq!(final_hash(1, 1), serial, "1 thread, parallel passes");
    assert_eq!(final_hash(2, 1), serial, "2 threads, parallel passes");
}
