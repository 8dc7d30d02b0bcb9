//! Results do not depend on the thread count.
//!
//! Contract: bitwise, no tolerance. Every parallel pass either writes per-item slots
//! (filter, force), concatenates per-range results in a fixed order (neighbour build),
//! takes an order-free maximum (rebuild check), or keeps each particle's sum in pair order
//! whatever the split (scatter over particle ranges); the energy sums are serial. So the
//! same run gives the same final state — positions, velocities, spins, forces, torques,
//! contact history and energy ledger, hashed — serially, on 1 thread with the parallel
//! passes forced on for every size, and on 2 threads. Two states are run: the sheared
//! seed cell from a loose start (contacts forming), and the steady `seed-collisional`
//! bench state tiled 3 × 2 (5472 particles: several chunks and ranges per pass, neighbour
//! rebuilds with Morton reorder).

mod common;
use common::state_hash;

use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};

fn final_hash(start: &ShearCell, steps: u64, threads: usize, parallel_min: usize) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut cell = start.clone();
        cell.set_parallel_min(parallel_min);
        let builds = cell.sim().neighbor_builds();
        cell.run(steps).unwrap();
        assert!(cell.sim().stats().contacts > 0);
        assert!(
            cell.sim().neighbor_builds() > builds,
            "the run rebuilds its list"
        );
        state_hash(&cell)
    })
}

fn same_on_all_thread_counts(start: &ShearCell, steps: u64, what: &str) {
    let serial = final_hash(start, steps, 1, usize::MAX);
    assert_eq!(
        final_hash(start, steps, 1, 1),
        serial,
        "{what}: 1 thread, parallel passes"
    );
    assert_eq!(
        final_hash(start, steps, 2, 1),
        serial,
        "{what}: 2 threads, parallel passes"
    );
}

#[test]
fn same_state_on_one_and_two_threads_from_a_loose_start() {
    let spec = ShearCellSpec::seed(0.04, 25_000.0, 30.0);
    let cell = ShearCell::new(&spec).unwrap();
    same_on_all_thread_counts(&cell, 3000, "loose start");
}

#[test]
fn same_state_on_one_and_two_threads_in_a_steady_tiled_state() {
    let cell = bagnold::shear::bench::prepare("seed-collisional")
        .unwrap()
        .tiled(3, 2)
        .unwrap();
    same_on_all_thread_counts(&cell, 300, "tiled steady state");
}

/// The stage timers (`Simulation::set_stage_timing`, on in `bagnold bench` only) read the
/// clock and nothing else: the same final state with them on and off, bitwise; off, the
/// stage times stay zero; on, the stages of 400 steps took some time.
#[test]
fn stage_timers_do_not_change_the_state() {
    let spec = ShearCellSpec::seed(0.04, 25_000.0, 30.0);
    let start = ShearCell::new(&spec).unwrap();
    let run = |timing: bool| {
        let mut cell = start.clone();
        cell.sim_mut().set_stage_timing(timing);
        let before = *cell.sim().stage_times();
        cell.run(400).unwrap();
        let t = *cell.sim().stage_times();
        let spent = (t.integrate_s + t.neighbor_s + t.filter_s + t.force_s + t.scatter_s)
            - (before.integrate_s
                + before.neighbor_s
                + before.filter_s
                + before.force_s
                + before.scatter_s);
        (state_hash(&cell), spent)
    };
    let (off, spent_off) = run(false);
    let (on, spent_on) = run(true);
    assert_eq!(off, on, "the timers changed the state");
    assert_eq!(spent_off, 0.0, "stage times kept with the timers off");
    assert!(spent_on > 0.0, "no stage time kept with the timers on");
}
