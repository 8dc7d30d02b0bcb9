//! Whole steps of the three standard scenes (steady sheared states), in particle-steps
//! per second. The scenes are those of `bagnold bench` and the LAMMPS peer.

use bagnold::shear::bench::prepare;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    for (name, n_steps) in [
        ("seed-dense", 200u64),
        ("seed-collisional", 200),
        ("tiled-100k", 5),
    ] {
        let mut cell = prepare(name).expect("scene");
        let n = cell.sim().particles().len() as u64;
        g.throughput(Throughput::Elements(n * n_steps));
        g.bench_function(name, |b| b.iter(|| cell.run(n_steps).expect("step")));
    }
    g.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
