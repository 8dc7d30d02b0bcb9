//! Helpers shared by the integration tests.

use bagnold::rng::Rng;
use bagnold::store::{Kind, ParticleInit, Particles};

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
