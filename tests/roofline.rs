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
    // The column stages: kick–drift and kick with rotation and no prediction read
    // x, v, F, 1/m and ω, T, 1/I (twice for the kicks) and write x, v, ω, v, ω.
    assert_eq!(
        (
            r.integration.reads_per_particle,
            r.integration.writes_per_particle
        ),
        (39, 15)
    );
    assert!(r.integration.pass_us > 0.0 && r.integration.memory_us > 0.0);
    assert_eq!(r.kinematic_power.particles, sim.kinematic().len());
    assert!(r.kinematic_power.particles > 0);
    let w = &r.kinematic_power;
    assert!(w.pass_us > 0.0 && w.loads_us > 0.0 && w.chain_us > 0.0);
    // The scatter goes over the force pass's touching pairs.
    assert_eq!(r.scatter.contacts, r.force.pairs);
    let s = &r.scatter;
    assert!(s.pass_us > 0.0 && s.particle_side_us > 0.0 && s.bookkeeping_us > 0.0);
}

/// The kinematic power's floors are its own arithmetic split: the chain over the stored
/// terms is the pass bit for bit (the same two subtractions per particle in list order),
/// and the loads' eight-way sum is the same sum in another order.
#[test]
fn the_power_floors_split_the_power_sum() {
    use bagnold::engine::integrator::{floors, kinematic_power};
    let cell = prepare("seed-dense").expect("scene");
    let (p, ids) = (cell.sim().particles(), cell.sim().kinematic());
    let power = kinematic_power(p, ids, false);
    assert!(power != 0.0);
    let mut terms = Vec::new();
    floors::power_terms(p, ids, &mut terms);
    assert_eq!(terms.len(), ids.len());
    assert_eq!(floors::power_chain(&terms).to_bits(), power.to_bits());
    // Reordering a sum of n terms moves it by at most ~n ulps of the largest partial sum;
    // 1e-12 relative to the sum of magnitudes is far above that and far below any term.
    let scale: f64 = terms.iter().map(|t| t[0].abs() + t[1].abs()).sum();
    assert!((floors::power_loads(p, ids) - power).abs() <= 1e-12 * scale);
    // Each particle's terms are those of the one-particle sum.
    for (k, &i) in ids.iter().enumerate().step_by(17) {
        let one = kinematic_power(p, &[i], false);
        assert_eq!(((0.0 - terms[k][0]) - terms[k][1]).to_bits(), one.to_bits());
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
