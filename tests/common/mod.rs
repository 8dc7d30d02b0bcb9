//! Helpers shared by the integration tests.

use bagnold::engine::rng::Rng;
use bagnold::engine::store::{Kind, ParticleInit, Particles};
use bagnold::scene::shear_cell::ShearCell;

#[allow(dead_code)] // not every test file uses every helper
/// `n` seed-paper spheres (d = 4 cm, 0.81–1.13 d) at uniform random positions in a cube of
/// side `l`, overlaps allowed: a stress case for neighbour searches.
pub fn random_packing(n: usize, l: f64, seed: u64) -> Particles {
    let mut rng = Rng::new(seed);
    let mut p = Particles::new();
    for _ in 0..n {
        p.push(ParticleInit {
            pos: [rng.range(0.0, l), rng.range(0.0, l), rng.range(0.0, l)],
            vel: [0.0; 3],
            omega: [0.0; 3],
            radius: 0.02 * rng.range(0.81, 1.13),
            density: 1095.0,
            kind: Kind::Free,
            material: 0,
            group: 0,
        });
    }
    p
}

/// Hash of everything a run's future depends on, and its energy ledger
/// ([`bagnold::Simulation::state_hash`]).
#[allow(dead_code)]
pub fn state_hash(cell: &ShearCell) -> u64 {
    cell.sim().state_hash()
}

#[allow(dead_code)]
/// The proptest configuration of the malformed-input tests: a fixed seed and no failure
/// files, so every run sees the same cases.
pub fn fixed_proptest(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6261_676e_6f6c_6421),
        ..proptest::test_runner::Config::default()
    }
}
