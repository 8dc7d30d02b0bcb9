//! `cargo run --release --example neighbor_build -- [SCENE] [REPS]`: the neighbour build
//! alone on a `bagnold bench` scene's prepared state (right after the rebuild's reorder, as
//! the step builds), the median and best of REPS builds, and a hash of the list's pairs in
//! order: two builds of the engine that print the same hash built the same list. Also
//! the reorder's `morton_order`. A quick A/B tool beside `cargo bench --bench neighbor`.

use bagnold::engine::neighbor::{morton_order, NeighborList};
use bagnold::shear::bench::{build_list, prepare};
use std::time::Instant;

fn main() {
    let name = std::env::args().nth(1).unwrap_or("seed-collisional".into());
    let reps: usize = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(2000);
    let mut cell = prepare(&name).expect("scene");
    cell.sim_mut().rebuild().expect("rebuild");
    let skin = cell.sim().config().skin;
    let mut nl = NeighborList::new(skin);
    let mut best = f64::MAX;
    let mut all = Vec::new();
    for _ in 0..reps {
        let t0 = Instant::now();
        build_list(cell.sim(), &mut nl).unwrap();
        let e = t0.elapsed().as_secs_f64();
        all.push(e);
        best = best.min(e);
    }
    all.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let med = all[all.len() / 2];
    let mut h: u64 = 1469598103934665603;
    for (a, b) in nl.i.iter().zip(&nl.j) {
        h = (h ^ (*a as u64) << 32 ^ *b as u64).wrapping_mul(1099511628211);
    }
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(
            morton_order(
                &cell.sim().particles().hot().pos,
                &cell.sim().particles().cold().radius,
                cell.sim().domain(),
                skin,
            )
            .unwrap(),
        );
    }
    let mo = t.elapsed().as_secs_f64() / reps as f64;
    println!("{name}: {} particles, {} pairs (hash {h:016x}); build median {:.1} us best {:.1} us; morton_order {:.1} us",
        cell.sim().particles().len(), nl.len(), med * 1e6, best * 1e6, mo * 1e6);
}
