//! `cargo run --release --example state_hash -- [SCENE] [STEPS] [THREADS]`: a hash of the
//! whole state (positions, velocities, spins, forces, torques, contact history, energy
//! ledger) after STEPS steps of a `bagnold bench` scene's prepared state on THREADS
//! threads: two builds of the engine (or two thread counts) that print the same hash ran
//! the same bits. `scripts/run-hash.sh` does this for the seed cells' runs; this one
//! reaches the large scenes, whose passes run in parallel (tiled-100k: 100 320 particles).

use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::bench::prepare;
use std::collections::hash_map::DefaultHasher;
use std::hash::Hasher;

fn state_hash(cell: &ShearCell) -> u64 {
    let mut hs = DefaultHasher::new();
    let sim = cell.sim();
    let h = sim.particles().hot();
    for col in [&h.pos, &h.vel, &h.omega, &h.force, &h.torque] {
        for c in col.cols() {
            c.iter().for_each(|v| hs.write_u64(v.to_bits()));
        }
    }
    let (pairs, states) = sim.contact_history();
    pairs.iter().for_each(|&k| hs.write_u32(k));
    let cols = states.shear.cols().into_iter().chain([&states.ks[..]]);
    for c in cols.chain(states.damping.cols()) {
        c.iter().for_each(|v| hs.write_u64(v.to_bits()));
    }
    let l = sim.ledger();
    let sums = [
        l.work_in,
        l.damping_normal,
        l.damping_tangential,
        l.friction_slip,
    ];
    for v in sums
        .into_iter()
        .chain([l.mindlin_stiffness, sim.stats().elastic_energy])
    {
        hs.write_u64(v.to_bits());
    }
    hs.finish()
}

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
            state_hash(&cell)
        );
    });
}
