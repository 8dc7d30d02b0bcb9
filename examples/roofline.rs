//! `cargo run --release --example roofline -- [SCENE] [ROUNDS] [--scalar]`: the roofline of
//! the filter and the force pass (µs; the records each reads, filled once a step before it,
//! apart) on a `bagnold bench` scene's prepared state (default
//! seed-collisional, 2000 rounds), on one thread: each pass as the step runs it beside
//! its memory half (only its scattered loads) and its arithmetic half (only the work on
//! values in lanes), and both halves in one loop on independent blocks (what the core
//! sustains doing both at once), timed in turn, medians (`Simulation::roofline`). "pass /
//! together" ≈ 1: the pass is at that bound; "pass / sum" ≈ 1: its loads and its
//! arithmetic do not overlap; "pass / larger half" ≈ 1 would be a perfect overlap. Then
//! the integration beside its loads and stores alone, the kinematic power beside its
//! loads and its chain of subtractions, and the scatter beside its particle side and the
//! bookkeeping that runs with it.

use bagnold::shear::bench::prepare_scene;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let scalar = args.iter().any(|a| a == "--scalar");
    args.retain(|a| a != "--scalar");
    let name = args.first().cloned().unwrap_or("seed-collisional".into());
    let rounds: usize = match args.get(1).map(|s| s.parse()) {
        None => 2000,
        Some(Ok(r)) => r,
        Some(Err(_)) => {
            eprintln!("error: ROUNDS must be a whole number, got {:?}", args[1]);
            std::process::exit(2);
        }
    };
    let mut scene = match prepare_scene(&name) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    scene.set_simd(!scalar);
    let r = match scene.sim().roofline(rounds) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    println!(
        "{name}: {} particles, {} lanes ({}), {} rounds, one thread; µs per pass (ns per block)",
        r.particles, r.lanes, r.simd_path, r.rounds
    );
    println!(
        "| pass | pairs | blocks | scattered loads / block | records fill | pass | memory half | arithmetic half | halves together | pass / larger half | pass / sum | pass / together |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (pass, f) in [("filter", &r.filter), ("force", &r.force)] {
        let ns = |us: f64| 1e3 * us / f.blocks.max(1) as f64;
        println!(
            "| {pass} | {} | {} | {} | {:.2} | {:.2} ({:.1}) | {:.2} ({:.1}) | {:.2} ({:.1}) | {:.2} ({:.1}) | {:.2} | {:.2} | {:.2} |",
            f.pairs,
            f.blocks,
            f.scattered_loads_per_block,
            f.records_us,
            f.pass_us,
            ns(f.pass_us),
            f.memory_us,
            ns(f.memory_us),
            f.arithmetic_us,
            ns(f.arithmetic_us),
            f.together_us,
            ns(f.together_us),
            f.over_bound(),
            f.over_sum(),
            f.over_together()
        );
    }
    let i = &r.integration;
    println!();
    println!("| stage | work | pass | floor | pass / floor | note |");
    println!("|---|---|---|---|---|---|");
    println!(
        "| integration (kick–drift + kick) | {} reads + {} writes per particle | {:.2} | {:.2} (traffic alone) | {:.2} | {:.1} GB/s |",
        i.reads_per_particle,
        i.writes_per_particle,
        i.pass_us,
        i.memory_us,
        i.over_memory(),
        i.gb_per_s(r.particles)
    );
    let w = &r.kinematic_power;
    println!(
        "| kinematic power (one call) | {} particles | {:.2} | {:.2} (loads and products) / {:.2} (chain) | {:.2} | ns per particle: {:.2} |",
        w.particles,
        w.pass_us,
        w.loads_us,
        w.chain_us,
        w.over_bound(),
        1e3 * w.pass_us / w.particles.max(1) as f64
    );
    let s = &r.scatter;
    println!(
        "| scatter | {} contacts | {:.2} | {:.2} (particle side) | {:.2} | bookkeeping beside it {:.2} |",
        s.contacts,
        s.pass_us,
        s.particle_side_us,
        s.over_particle_side(),
        s.bookkeeping_us
    );
}
