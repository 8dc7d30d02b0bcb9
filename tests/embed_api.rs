//! The embedding API's edits between steps keep the neighbour list, the contact history and
//! the forces right.
//!
//! Contract (all bitwise, no tolerance: an edit recomputes the last force pass from the
//! history that pass read, and every pair's law result depends only on that pair, so
//! where the pair order is the same the sums are the same bits; the Morton sort is stable
//! and the list is rebuilt after an edit, so a scene built with or without a particle
//! lists the other particles' pairs in the same order):
//! - removing a particle gives the forces, torques and histories of a scene built without
//!   it, and the same run for 200 steps after;
//! - adding a particle gives those of a scene built with it;
//! - removing a particle mid-run keeps every other pair's stored shear force and drops the
//!   removed particle's; the kept ones are recomputed from the history the last pass read
//!   but with the velocities after the step's last half kick (the pass read them before
//!   it), so they agree with the last pass's to [`TOL_MID_RUN_SLIDING`] of their magnitude
//!   (a sticking pair to rounding, [`TOL_MID_RUN`]; a sliding one moves along vt), not
//!   bitwise;
//! - a measurement between steps (the last pass recomputed with its contacts recorded)
//!   leaves the run bitwise as it was;
//! - pinned columns (for views a foreign runtime holds) keep their addresses through
//!   rebuilds and give the same run, bitwise;
//! - a run stopped by its hook, saved with `RunState::save`, loaded with `RunState::load`
//!   and continued with `run_from` ends with the summary and samples of a run never
//!   stopped, bitwise (but for the summary's wall-clock fields), its observer seeing the
//!   progress go on from where it was; a damaged checkpoint is refused by name. (A 60-
//!   particle cell to strain 0.6, about 20 000 steps: a fraction of a second.)
//!
//! Scenes: the seed cell (912 particles) after 300 steps, so that the flow touches and
//! moves; each test takes well under a second in release.

mod common;

use bagnold::{
    run_from, Control, Domain, Kind, ParticleInit, Particles, Progress, RunObserver, RunState,
    ShearCell, ShearCellSpec, Simulation, Summary,
};

/// Relative agreement of a kept history after a mid-run removal with the last pass's, for
/// a sticking pair (reported, not asserted: which pairs stick is the state's): the stored force changes by ks·vt·dt a step, a few per cent of itself; the
/// half kick changes vt by F dt / 2m, a small part of vt, so the difference is a small part
/// of a small part (observed: 2.4e-17 at 50 steps per contact, rounding); 1e-9 is far below
/// any physics.
const TOL_MID_RUN: f64 = 1e-9;

/// The bound for every pair: a contact sliding with vt along −Fs (or at the slip/stick edge)
/// changes its stored force by ks·dt·Δvt along it, Δvt ≤ F dt (1/2mi + 1/2mj), so by up to
/// ≈ (ω dt)² ≈ (π/N)² of itself: 8e-3 at the default N = 35 steps per contact. Measured at
/// 35: 2.0e-3 in 2 of the 3 kept pairs (the third to rounding), each scaled along itself, as
/// sliding along vt gives. (Until 2026-12-22 the test held every pair to [`TOL_MID_RUN`]:
/// its state at 50 steps per contact had no sliding pair.)
const TOL_MID_RUN_SLIDING: f64 = 1e-2;

/// The seed cell after 300 steps.
fn running_cell() -> ShearCell {
    let mut cell = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
    cell.run(300).unwrap();
    cell
}

/// The cell's particles as they are now, in their current order.
fn inits(cell: &ShearCell) -> Vec<ParticleInit> {
    let p = cell.sim().particles();
    (0..p.len())
        .map(|i| ParticleInit {
            pos: p.positions().get(i),
            vel: p.velocities().get(i),
            omega: p.angular_velocities().get(i),
            radius: p.radii()[i],
            density: cell.spec().material.density_kg_m3,
            kind: p.kinds()[i],
            material: p.material_indices()[i],
            group: p.groups()[i],
        })
        .collect()
}

/// A fresh simulation of `inits` in the cell's box, materials and configuration.
fn sim_of(cell: &ShearCell, inits: &[ParticleInit]) -> Simulation {
    let mut p = Particles::new();
    for &i in inits {
        p.push(i);
    }
    let s = cell.sim();
    let dom: Domain = *s.domain();
    let mut sim = Simulation::new(p, dom, s.materials().to_vec(), vec![], *s.config()).unwrap();
    sim.set_reference_flow(s.reference_flow().copied());
    sim
}

/// Forces, torques, positions and velocities by id, as bits.
fn by_id(sim: &Simulation) -> Vec<(u32, Vec<u64>)> {
    let p = sim.particles();
    let mut rows: Vec<(u32, Vec<u64>)> = (0..p.len())
        .map(|i| {
            let mut v = Vec::new();
            for col in [
                p.forces(),
                p.torques(),
                p.positions(),
                p.velocities(),
                p.angular_velocities(),
            ] {
                v.extend(col.get(i).map(f64::to_bits));
            }
            (p.ids()[i], v)
        })
        .collect();
    rows.sort_by_key(|r| r.0);
    rows
}

/// A flow particle with the most contacts (by its index in the cell's current order).
fn busy_flow_particle(cell: &ShearCell) -> usize {
    let sim = cell.sim();
    let nl = sim.neighbor_list();
    let p = sim.particles();
    let mut touching = vec![0usize; p.len()];
    for k in 0..nl.len() {
        let (i, j) = (nl.i[k] as usize, nl.j[k] as usize);
        let (a, b) = (p.ids()[i], p.ids()[j]);
        if sim.shear_history(a, b).is_some_and(|s| s != [0.0; 3]) {
            touching[i] += 1;
            touching[j] += 1;
        }
    }
    (0..p.len())
        .filter(|&i| p.groups()[i] == bagnold::group::FLOW && p.kinds()[i] == Kind::Free)
        .max_by_key(|&i| touching[i])
        .unwrap()
}

#[test]
fn removing_a_particle_matches_a_scene_built_without_it() {
    let cell = running_cell();
    let all = inits(&cell);
    let k = busy_flow_particle(&cell);
    let mut rest = all.clone();
    rest.remove(k);
    // A built with every particle, then k removed (ids are push order: k's id is k);
    // B built without k, so its ids above k are one lower.
    let mut a = sim_of(&cell, &all);
    let mut b = sim_of(&cell, &rest);
    let n_contacts = a.stats().contacts;
    a.remove_particles(&[k as u32]).unwrap();
    assert!(a.stats().contacts < n_contacts, "k touched something");
    assert_eq!(a.particles().len(), b.particles().len());
    let relabel = |rows: Vec<(u32, Vec<u64>)>| -> Vec<(u32, Vec<u64>)> {
        rows.into_iter()
            .map(|(id, v)| (if id > k as u32 { id - 1 } else { id }, v))
            .collect()
    };
    assert_eq!(relabel(by_id(&a)), by_id(&b), "right after the removal");
    assert_eq!(a.stats().contacts, b.stats().contacts);
    a.run(200).unwrap();
    b.run(200).unwrap();
    assert_eq!(relabel(by_id(&a)), by_id(&b), "200 steps later");
}

#[test]
fn adding_a_particle_matches_a_scene_built_with_it() {
    let cell = running_cell();
    let all = inits(&cell);
    let k = busy_flow_particle(&cell);
    // The busy particle last, so that its id is the next one in both scenes.
    let mut order = all.clone();
    let moved = order.remove(k);
    order.push(moved);
    let mut a = sim_of(&cell, &order[..order.len() - 1]);
    let b = sim_of(&cell, &order);
    let ids = a.add_particles(&[moved]).unwrap();
    assert_eq!(ids, vec![(order.len() - 1) as u32]);
    assert_eq!(by_id(&a), by_id(&b));
    assert_eq!(a.stats().contacts, b.stats().contacts);
}

#[test]
fn removing_mid_run_keeps_the_other_histories() {
    let mut cell = running_cell();
    let k = busy_flow_particle(&cell);
    let gone = cell.sim().particles().ids()[k];
    let histories = |cell: &ShearCell| {
        let sim = cell.sim();
        let (nl, ids) = (sim.neighbor_list(), sim.particles().ids());
        let mut h: Vec<((u32, u32), [u64; 3])> = (0..nl.len())
            .map(|q| {
                let (a, b) = (ids[nl.i[q] as usize], ids[nl.j[q] as usize]);
                let (a, b) = (a.min(b), a.max(b));
                ((a, b), sim.shear_history(a, b).unwrap().map(f64::to_bits))
            })
            .filter(|(_, s)| s.iter().any(|&x| f64::from_bits(x) != 0.0))
            .collect();
        h.sort();
        h
    };
    let before = histories(&cell);
    cell.remove_particles(&[gone]).unwrap();
    let after = histories(&cell);
    let kept: Vec<_> = before
        .iter()
        .filter(|((a, b), _)| *a != gone && *b != gone)
        .cloned()
        .collect();
    assert!(
        kept.len() < before.len(),
        "the removed particle had contacts"
    );
    let pairs = |h: &[((u32, u32), [u64; 3])]| h.iter().map(|e| e.0).collect::<Vec<_>>();
    assert_eq!(pairs(&after), pairs(&kept), "the same pairs keep a history");
    let mut worst = 0.0f64;
    let mut beyond = 0usize;
    for ((_, a), (_, b)) in after.iter().zip(&kept) {
        let (a, b) = (a.map(f64::from_bits), b.map(f64::from_bits));
        let norm = b.iter().map(|x| x * x).sum::<f64>().sqrt();
        let diff = (0..3).map(|d| (a[d] - b[d]).powi(2)).sum::<f64>().sqrt();
        worst = worst.max(diff / norm);
        beyond += usize::from(diff / norm >= TOL_MID_RUN);
    }
    eprintln!(
        "largest relative change of a kept history: {worst:e}; {beyond} of {} beyond {TOL_MID_RUN:e}",
        kept.len()
    );
    // Every kept pair within the sliding bound; a pair lost or swapped would differ by
    // its whole size.
    assert!(worst < TOL_MID_RUN_SLIDING, "{worst:e}");
    assert!(cell.sim().particles().ids().iter().all(|&id| id != gone));
    // A platform particle is refused, by name.
    let plat = cell.sim().particles().groups().iter().position(|&g| g != 0);
    let plat_id = cell.sim().particles().ids()[plat.unwrap()];
    let err = cell.remove_particles(&[plat_id]).unwrap_err().to_string();
    assert!(err.contains("flow particle"), "{err}");
    cell.run(100).unwrap();
}

#[test]
fn measuring_between_steps_leaves_the_run_as_it_was() {
    let mut a = running_cell();
    let mut b = a.clone();
    let s = a.measure(&Default::default()).unwrap();
    assert!(s.void_ratio.is_finite() && s.particles_in_sphere > 0);
    assert_eq!(common::state_hash(&a), common::state_hash(&b));
    a.run(100).unwrap();
    b.run(100).unwrap();
    assert_eq!(common::state_hash(&a), common::state_hash(&b));
}

#[test]
fn pinned_columns_keep_their_addresses_and_the_run() {
    let mut a = running_cell();
    let mut b = a.clone();
    b.set_pinned_columns(true);
    let addr = |c: &ShearCell| {
        let p = c.sim().particles();
        let v3 = |c: &bagnold::Vec3Cols| [c.x(), c.y(), c.z()].map(|s| s.as_ptr() as usize);
        let mut at = vec![p.radii().as_ptr() as usize];
        for c in [
            p.positions(),
            p.velocities(),
            p.angular_velocities(),
            p.forces(),
            p.torques(),
        ] {
            at.extend(v3(c));
        }
        at
    };
    let before = addr(&b);
    let builds = b.sim().neighbor_builds();
    // Until the list has been rebuilt (and the particles reordered) twice.
    while b.sim().neighbor_builds() < builds + 2 {
        a.run(100).unwrap();
        b.run(100).unwrap();
        // A measurement between steps records the contacts with a pass whose forces and
        // torques are then put back: in place, not as new columns.
        a.measure(&Default::default()).unwrap();
        b.measure(&Default::default()).unwrap();
        assert!(b.sim().steps() < 50_000, "the run rebuilds its list");
    }
    assert_eq!(addr(&b), before);
    assert_eq!(common::state_hash(&a), common::state_hash(&b));
}

/// The summary as JSON with its wall-clock fields zeroed (they are the run's clock).
fn without_clock(s: &Summary) -> String {
    let mut s = s.clone();
    s.wall_s = 0.0;
    s.particle_steps_per_s = 0.0;
    serde_json::to_string(&s).unwrap()
}

/// Records the steps of the progress reports it sees.
struct Steps(Vec<u64>);

impl RunObserver for Steps {
    fn progress(&mut self, p: &Progress) {
        self.0.push(p.steps);
    }
}

#[test]
fn a_saved_run_loads_and_continues_bitwise() {
    let profile = bagnold::profile::parse(
        "[particles]\nd_m = 0.04\n[drive]\nsigma_n_pa = 950.0\nshear_velocity_m_per_s = 2.6\n\
         [cell]\nlx_d = 3.0\nly_d = 3.0\nheight_d = 4.0\nparticles = 60\n\
         [measure]\nmin_strain = 0.2\nmax_strain = 0.6\n",
        &[],
    )
    .unwrap();
    let settings = profile.run_settings();
    let go_on = |_: &ShearCell, _: &mut RunState| Ok(Control::Continue);

    let mut cell = ShearCell::from_profile(&profile).unwrap();
    let mut state = RunState::new(&cell, &settings);
    let mut seen = Steps(Vec::new());
    let want = run_from(&mut cell, &settings, &mut state, go_on, &mut seen).unwrap();
    let want_samples = state.samples.clone();
    assert!(want.steps > 10_000, "{} steps", want.steps);

    let mut cell = ShearCell::from_profile(&profile).unwrap();
    let mut state = RunState::new(&cell, &settings);
    let stop_at = |c: &ShearCell, _: &mut RunState| {
        Ok(match c.sim().steps() >= 7_777 {
            true => Control::Stop,
            false => Control::Continue,
        })
    };
    let mut before = Steps(Vec::new());
    let stopped = run_from(&mut cell, &settings, &mut state, stop_at, &mut before).unwrap();
    assert_eq!(stopped.stop_reason, "interrupted");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.ckpt");
    state.save(&cell, &path).unwrap();
    drop((cell, state));

    let (mut cell, mut state) = RunState::load(&path).unwrap();
    assert_eq!(cell.sim().steps(), 7_777);
    let mut after = Steps(Vec::new());
    let got = run_from(&mut cell, &settings, &mut state, go_on, &mut after).unwrap();
    assert_eq!(without_clock(&got), without_clock(&want));
    // Debug prints each f64 in its shortest round-trip form: equal text, equal bits.
    assert_eq!(format!("{:?}", state.samples), format!("{want_samples:?}"));
    // The progress goes on where it was: the two sessions report the steps one run does.
    assert_eq!([before.0, after.0].concat(), seen.0);

    let mut bytes = std::fs::read(&path).unwrap();
    let at = bytes.len() - 9;
    bytes[at] ^= 1;
    std::fs::write(&path, &bytes).unwrap();
    let err = RunState::load(&path).unwrap_err().to_string();
    assert!(err.contains("run.ckpt") && err.contains("corrupt"), "{err}");
}
