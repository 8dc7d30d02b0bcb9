//! Whole steps of the standard scenes (steady sheared states), in particle-steps per
//! second. The scenes are those of `bagnold bench` and the LAMMPS peer; then what the
//! model's ingredients cost: the collisional cell with every step part compiled in but
//! off (`--widest-step`: gravity, walls; the ledger on as in the cell) against the step
//! compiled for it, and the same gas with the full law and frictionless without rotation.

use bagnold::shear::bench::{prepare_scene, Scene};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    for (name, n_steps) in [
        ("seed-dense", 200u64),
        ("seed-collisional", 200),
        ("tiled-100k", 5),
    ] {
        let mut scene = prepare_scene(name).expect("scene");
        bench_scene(&mut g, name, &mut scene, n_steps);
    }
    g.finish();
}

fn ingredients(c: &mut Criterion) {
    let mut g = c.benchmark_group("ingredients");
    g.sample_size(20);
    let mut cell = prepare_scene("seed-collisional").expect("scene");
    let mut widest = prepare_scene("seed-collisional").expect("scene");
    widest.set_widest_step(true);
    bench_scene(&mut g, "seed-collisional", &mut cell, 200);
    bench_scene(&mut g, "seed-collisional-widest-step", &mut widest, 200);
    for name in ["gas-full", "gas-frictionless"] {
        let mut scene = prepare_scene(name).expect("scene");
        bench_scene(&mut g, name, &mut scene, 50);
    }
    g.finish();
}

fn bench_scene(
    g: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>,
    name: &str,
    scene: &mut Scene,
    n_steps: u64,
) {
    let n = scene.sim().particles().len() as u64;
    g.throughput(Throughput::Elements(n * n_steps));
    g.bench_function(name, |b| b.iter(|| scene.run(n_steps).expect("step")));
}

criterion_group!(benches, steps, ingredients);
criterion_main!(benches);
