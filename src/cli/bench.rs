//! `bagnold bench`: time the standard scenes outside criterion.

use bagnold::shear::bench::{prepare_scene, time_steps, SCENES};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// seed-dense, seed-collisional or tiled-100k (default: all three), or gas-full or
    /// gas-frictionless.
    #[arg(long)]
    scene: Option<String>,
    /// Worker threads (default: 1).
    #[arg(long, default_value_t = 1, value_parser = super::thread_count)]
    threads: usize,
    /// Timed steps (default: 20000 for the seed cells, 1000 for tiled-100k).
    #[arg(long)]
    steps: Option<u64>,
    /// Print one JSON object per scene.
    #[arg(long)]
    json: bool,
    /// Force the scalar reference kernel.
    #[arg(long)]
    scalar: bool,
    /// The contact law's arithmetic: f64 (default) or mixed (the law in f32 lanes).
    #[arg(long, value_parser = parse_precision)]
    precision: Option<bagnold::engine::sim::Precision>,
    /// Run the step with gravity, walls and the energy ledger compiled in, each off at
    /// run time when the scene has none (the cost of compiled-in but unused parts).
    #[arg(long)]
    widest_step: bool,
    /// Rebuild the neighbour list for the particles' departures from the shear flow the
    /// scene imposes, not from one fitted to them at each build (what the fit saves; the
    /// same prepared state).
    #[arg(long)]
    imposed_flow: bool,
}

/// `f64` or `mixed`, as a profile's `time.precision`.
fn parse_precision(s: &str) -> Result<bagnold::engine::sim::Precision, String> {
    bagnold::engine::sim::Precision::parse(s).map_err(|e| e.to_string())
}

pub fn run(a: Args) -> bagnold::Result<()> {
    if a.steps == Some(0) {
        return Err(bagnold::Error::invalid("--steps", 0, ">= 1 timed step"));
    }
    super::warn_threads(Some(a.threads));
    let pool = bagnold::shear::threads::pool(a.threads, "--threads")?;
    let scenes: Vec<String> = match a.scene {
        Some(s) => vec![s],
        None => SCENES.iter().map(|s| s.to_string()).collect(),
    };
    for name in scenes {
        let r = pool.install(|| -> bagnold::Result<_> {
            let mut scene = prepare_scene(&name)?;
            scene.set_simd(!a.scalar);
            if let Some(p) = a.precision {
                scene.set_precision(p);
            }
            scene.set_widest_step(a.widest_step);
            scene.set_imposed_flow_only(a.imposed_flow);
            let steps = a
                .steps
                .unwrap_or(if scene.sim().particles().len() > 10_000 {
                    1000
                } else {
                    20_000
                });
            time_steps(&name, &mut scene, steps)
        })?;
        if a.json {
            println!(
                "{}",
                serde_json::to_string(&r).map_err(|e| bagnold::Error::Io(e.to_string()))?
            );
        } else {
            println!(
                "{:<17} {:>7} particles  {} thread(s)  {:>7} steps  {:>8.3} s  {:.3e} particle-steps/s  ({:.2} contacts/particle, {} rebuilds; model: {}{}{})",
                r.scene, r.particles, r.threads, r.steps, r.wall_s, r.particle_steps_per_s,
                r.contacts_per_particle, r.neighbor_builds, r.model,
                if r.widest_step { ", widest step" } else { "" },
                if r.imposed_flow { ", imposed flow" } else { "" }
            );
            println!(
                "    kernels: {}, law in {} (build targets {})",
                r.simd_path, r.precision, r.build_target
            );
            let s = &r.stages;
            println!(
                "    time: integrate {:.0} %, neighbour {:.0} %, filter {:.0} %, force {:.0} %, scatter {:.0} %, servo+checks {:.0} %",
                100.0 * s.integrate, 100.0 * s.neighbor, 100.0 * s.filter, 100.0 * s.force,
                100.0 * s.scatter, 100.0 * s.servo_and_checks
            );
            println!(
                "    neighbour: rebuilds {:.0} µs each (reorder {:.0} %, build {:.0} %, history {:.0} % of the step), the rest the motion test",
                s.rebuild_us, 100.0 * s.rebuild_reorder, 100.0 * s.rebuild_build,
                100.0 * s.rebuild_history
            );
        }
    }
    Ok(())
}
