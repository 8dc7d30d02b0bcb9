//! The neighbour build alone, as the step runs it right after the rebuild's reorder, on the
//! prepared seed collisional cell and its 100 000-particle tiling, in particles per second.

use bagnold::engine::neighbor::NeighborList;
use bagnold::shear::bench::{build_list, prepare};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn build(c: &mut Criterion) {
    let mut g = c.benchmark_group("neighbor_build");
    g.sample_size(10);
    for name in ["seed-collisional", "tiled-100k"] {
        let mut cell = prepare(name).expect("scene");
        // As the step builds: right after the rebuild's reorder (row order).
        cell.sim_mut().rebuild().expect("rebuild");
        let p = cell.sim().particles();
        let mut nl = NeighborList::new(cell.sim().config().skin);
        g.throughput(Throughput::Elements(p.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| build_list(cell.sim(), &mut nl).expect("build"))
        });
    }
    g.finish();
}

criterion_group!(benches, build);
criterion_main!(benches);
