//! The model's ingredients, each switched on by the scene that needs it
//! (`engine::sim::ingredients`, a profile's `[model]`).
//!
//! Contracts, bitwise where a switch must not change the physics:
//! 1. the step with every step part compiled in (gravity, walls, ledger; each off at run
//!    time) gives the bits of the step compiled for the scene, for the seed cell and for
//!    a gas without the ledger;
//! 2. the SIMD path equals the scalar reference over whole runs of the gas with the full
//!    law and frictionless without rotation (the pair sets the gas scenes pick);
//! 3. turning the ledger off leaves the trajectory bitwise as it was and books nothing;
//! 4. `[model]` is validated with errors naming the key, the value and what is allowed,
//!    and its defaults are the cell without the section (bitwise the same run).
//!
//! Runs are short (a few hundred steps of 912 or 1000 particles): about 2 s in all.

mod common;
use common::state_hash;

use bagnold::engine::sim::Simulation;
use bagnold::scene::gas::{gas_simulation, GasModel, GasSpec};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};
use bagnold::shear::profile;

/// Every bit of a bare simulation's state that a step writes.
fn sim_bits(sim: &Simulation) -> Vec<u64> {
    let h = sim.particles().hot();
    let mut v: Vec<u64> = [&h.pos, &h.vel, &h.omega, &h.force, &h.torque]
        .iter()
        .flat_map(|c| c.cols().into_iter().flatten().map(|x| x.to_bits()))
        .collect();
    let l = sim.ledger();
    v.extend([l.work_in, l.damping_normal, l.friction_slip].map(f64::to_bits));
    v
}

fn gas(model: GasModel, ledger: bool) -> Simulation {
    let spec = GasSpec::seed(1000, 0.3, 5);
    let mut sim = gas_simulation(&spec, model).unwrap();
    let mut cfg = *sim.config();
    cfg.ledger = ledger;
    if !ledger {
        // The ledger is a run-wide choice: a new simulation of the same particles.
        let p = sim.particles().clone();
        let dom = *sim.domain();
        let mats = sim.materials().to_vec();
        sim = Simulation::new(p, dom, mats, vec![], cfg).unwrap();
    }
    sim
}

#[test]
fn the_widest_step_gives_the_scenes_bits() {
    // The collisional seed cell, fast enough that 1000 steps from the start collide.
    let start = ShearCell::new(&ShearCellSpec::seed(0.04, 25000.0, 58.0)).unwrap();
    let run = |widest: bool| {
        let mut cell = start.clone();
        cell.sim_mut().set_widest_step(widest);
        cell.run(1000).unwrap();
        let (c, b) = (cell.sim().stats().contacts, cell.sim().neighbor_builds());
        assert!(c > 20 && b > 1, "{c} contacts, {b} builds");
        state_hash(&cell)
    };
    assert_eq!(run(true), run(false), "seed cell");
    for ledger in [true, false] {
        let run = |widest: bool| {
            let mut sim = gas(GasModel::full(), ledger);
            sim.set_widest_step(widest);
            sim.run(300).unwrap();
            sim_bits(&sim)
        };
        assert_eq!(run(true), run(false), "gas, ledger {ledger}");
    }
}

#[test]
fn gas_runs_match_scalar_bitwise() {
    for model in [GasModel::full(), GasModel::frictionless()] {
        let run = |simd: bool| {
            let mut sim = gas(model, true);
            sim.set_simd(simd);
            sim.run(400).unwrap();
            (sim_bits(&sim), sim.stats().contacts)
        };
        let (a, contacts) = run(true);
        assert!(contacts > 0, "{model:?}: contacts in the last pass");
        assert_eq!(a, run(false).0, "{model:?}");
    }
}

#[test]
fn the_ledger_off_leaves_the_trajectory_and_books_nothing() {
    let run = |ledger: bool| {
        let mut sim = gas(GasModel::full(), ledger);
        sim.run(400).unwrap();
        let h = sim.particles().hot();
        let bits: Vec<u64> = [&h.pos, &h.vel, &h.omega]
            .iter()
            .flat_map(|c| c.cols().into_iter().flatten().map(|x| x.to_bits()))
            .collect();
        (bits, *sim.ledger(), sim.stats().elastic_energy)
    };
    let (on, ledger_on, elastic_on) = run(true);
    let (off, ledger_off, elastic_off) = run(false);
    assert_eq!(on, off, "the same trajectory");
    assert!(
        ledger_on.damping_normal > 0.0 && elastic_on > 0.0,
        "{ledger_on:?}"
    );
    assert_eq!(
        (ledger_off.damping_normal, ledger_off.work_in, elastic_off),
        (0.0, 0.0, 0.0)
    );
    // And the energy check, which reads the ledger, is refused without it.
    let sim = gas(GasModel::full(), true);
    let mut cfg = *sim.config();
    (cfg.ledger, cfg.check_every) = (false, 1000);
    let p = sim.particles().clone();
    let err = Simulation::new(p, *sim.domain(), sim.materials().to_vec(), vec![], cfg)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("check_every") && err.contains("ledger"),
        "{err}"
    );
}

const BASE: &str =
    "[particles]\nd_m = 0.04\n[drive]\nsigma_n_pa = 950.0\nshear_velocity_m_per_s = 3.0\n";

fn model_error(sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    profile::parse(BASE, &sets).unwrap_err().to_string()
}

#[test]
fn model_errors_name_the_key_the_value_and_what_is_allowed() {
    let e = model_error(&["model.gravity=true"]);
    assert!(
        e.contains("model.gravity") && e.contains("true") && e.contains("false"),
        "{e}"
    );
    let e = model_error(&["model.platforms=\"walls\""]);
    assert!(
        e.contains("model.platforms") && e.contains("\"walls\"") && e.contains("\"particles\""),
        "{e}"
    );
    let e = model_error(&["material.friction=0", "model.friction=true"]);
    assert!(
        e.contains("model.friction") && e.contains("material.friction = 0"),
        "{e}"
    );
    let e = model_error(&["material.restitution=1", "model.damping=true"]);
    assert!(
        e.contains("model.damping") && e.contains("material.restitution = 1"),
        "{e}"
    );
    let e = model_error(&["model.spin=true"]);
    assert!(e.contains("model.spin") && e.contains("rotation"), "{e}");
    // Switching off what the material has is allowed.
    let p = profile::parse(BASE, &["model.friction=false".into()]).unwrap();
    let cell = ShearCell::from_profile(&p).unwrap();
    assert_eq!(
        cell.sim().ingredients().names_on(),
        ["rotation", "damping", "ledger"]
    );
}

#[test]
fn the_model_defaults_are_the_cell_without_the_section() {
    let stated = "[model]\nrotation = true\nfriction = true\ndamping = true\ngravity = false\n\
                  platforms = \"particles\"\nkinetic_stress = true\nledger = true\n";
    let run = |text: &str| {
        let p = profile::parse(text, &[]).unwrap();
        let mut cell = ShearCell::from_profile(&p).unwrap();
        cell.run(200).unwrap();
        state_hash(&cell)
    };
    assert_eq!(run(BASE), run(&format!("{BASE}{stated}")));
}
