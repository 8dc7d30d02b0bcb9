//! The pairs the force pass tests for contact.
//!
//! Contract: the neighbour list is sorted by each pair's gap at the build, and after every
//! step only its leading "live" pairs are tested for contact, those whose gap at the
//! build is below the most any listed pair's separation can have changed since
//! (`NeighborList::pair_bound`: twice the largest excess displacement plus the imposed
//! shear across the pair's height). The skipped pairs are provably apart, so at every
//! step of a sheared cell, dense and collisional, with rebuilds and reorders, the touching
//! list from the live pairs equals the touching list over the whole list: exact equality,
//! no tolerance. The test also checks that pairs are skipped at all (else it would test
//! nothing).

use bagnold::engine::kernel::filter;
use bagnold::shear::bench::prepare;

#[test]
fn live_pairs_hold_every_touching_pair() {
    for name in ["seed-collisional", "seed-dense"] {
        let mut cell = prepare(name).unwrap();
        let builds = cell.sim().neighbor_builds();
        let (mut skipped, mut tested, mut touching) = (0usize, 0usize, 0usize);
        for step in 0..2000 {
            cell.step().unwrap();
            let sim = cell.sim();
            let nlist = sim.neighbor_list();
            let (pos, radius) = (&sim.particles().hot().pos, &sim.particles().cold().radius);
            let mut whole = nlist.clone();
            whole.limit_to(f64::INFINITY);
            assert_eq!(whole.live(), whole.len());
            let (mut live, mut all) = (Vec::new(), Vec::new());
            filter::<f64>(nlist, pos, radius, sim.domain(), usize::MAX, &mut live);
            filter::<f64>(&whole, pos, radius, sim.domain(), usize::MAX, &mut all);
            assert_eq!(live, all, "{name}, step {step}");
            skipped += whole.len() - nlist.live();
            tested += nlist.live();
            touching += all.len();
        }
        let rebuilt = cell.sim().neighbor_builds() - builds;
        eprintln!(
            "{name}: {rebuilt} rebuilds; per step {:.0} pairs tested, {:.0} skipped, {:.0} touching",
            tested as f64 / 2000.0,
            skipped as f64 / 2000.0,
            touching as f64 / 2000.0
        );
        assert!(rebuilt >= 3, "{name}: the window must span rebuilds");
        assert!(skipped > 0, "{name}: no pair was ever skipped");
    }
}
