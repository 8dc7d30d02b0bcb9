//! `Simulation::roofline`: the pair passes' halves on a sheared state, on a copy.

use bagnold::engine::real::LANES;
use bagnold::engine::sim::Precision;
use bagnold::shear::bench::prepare;

#[test]
fn roofline_counts_the_passes_and_leaves_the_state() {
    let cell = prepare("seed-collisional").expect("scene");
    let sim = cell.sim();
    let before = sim.state_hash();
    let r = sim.roofline(20).expect("roofline");
    // On a copy: the simulation is bit for bit as it was.
    assert_eq!(sim.state_hash(), before);
    assert_eq!(r.particles, sim.particles().len());
    assert_eq!(r.lanes, LANES);
    // The filter goes over the live pairs, the force pass over those touching; both
    // halves time the full blocks.
    let live = sim.neighbor_list().live();
    assert_eq!(r.filter.pairs, live);
    assert_eq!(r.filter.blocks, live / LANES);
    assert!(r.force.pairs > 0 && r.force.pairs < live);
    assert_eq!(r.force.blocks, r.force.pairs / LANES);
    // The seed cell's law has rotation, friction and the ledger's dashpot forces: 29
    // gathered columns per block.
    assert_eq!(r.force.scattered_loads_per_block, 29 * LANES);
    for f in [&r.filter, &r.force] {
        assert!(f.pass_us > 0.0 && f.memory_us > 0.0 && f.arithmetic_us > 0.0);
        assert!(f.together_us > 0.0 && f.records_us > 0.0);
    }
}

#[test]
fn roofline_refuses_zero_rounds_and_the_mixed_law() {
    let mut cell = prepare("seed-collisional").expect("scene");
    let e = cell.sim().roofline(0).unwrap_err().to_string();
    assert!(e.contains("rounds") && e.contains("at least 1"), "{e}");
    cell.sim_mut().set_precision(Precision::Mixed);
    let e = cell.sim().roofline(5).unwrap_err().to_string();
    assert!(e.contains("time.precision") && e.contains("mixed"), "{e}");
}
