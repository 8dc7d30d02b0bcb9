//! The contact kernel alone: the force pass of one step (filter, law, scatter) with the
//! neighbour list fixed, on the prepared seed cells, in particles per second.

use bagnold::shear::bench::prepare;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn kernel(c: &mut Criterion) {
    let mut g = c.benchmark_group("contact_kernel");
    for name in ["seed-dense", "seed-collisional"] {
        let mut cell = prepare(name).expect("scene");
        g.throughput(Throughput::Elements(cell.sim().particles().len() as u64));
        g.bench_function(name, |b| b.iter(|| cell.sim_mut().recompute_forces()));
    }
    g.finish();
}

criterion_group!(benches, kernel);
criterion_main!(benches);
