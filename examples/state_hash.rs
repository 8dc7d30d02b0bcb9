//! `cargo run --release --example state_hash -- [SCENE] [STEPS] [THREADS]`: a hash of the
//! whole state (`Simulation::state_hash`: positions, velocities, spins, forces, torques,
//! contact history, energy ledger) after STEPS steps of a `bagnold bench` scene's prepared
//! state on THREADS threads: two builds of the engine (or two thread counts) that print the same hash ran
//! the same bits. `scripts/run-hash.sh` does this for the seed cells' runs; this one
//! reaches the large scenes, whose passes run in parallel (tiled-100k: 100 320 particles).

use bagnold::shear::bench::prepare;

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let name = arg(1).unwrap_or("tiled-100k".into());
    let steps: u64 = arg(2).map(|s| s.parse().expect("STEPS")).unwrap_or(200);
    let threads: usize = arg(3).map(|s| s.parse().expect("THREADS")).unwrap_or(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut cell = prepare(&name).expect("scene");
        let builds = cell.sim().neighbor_builds();
        cell.run(steps).expect("run");
        println!(
            "{name} {steps} steps {threads} thread(s): {} rebuilds, state {:016x}",
            cell.sim().neighbor_builds() - builds,
            cell.sim().state_hash()
        );
    });
}
