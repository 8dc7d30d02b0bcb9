//! The neighbour list and the contact history it carries.
//!
//! Contract:
//! - the Verlet list (Morton-ordered cells, periodic images folded in) holds exactly the
//!   pairs a brute-force O(N²) minimum-image search finds within rᵢ + rⱼ + skin, on random
//!   polydisperse packings periodic in all axes, in x and y only, and in none; exact
//!   equality of the pair sets (no tolerance: both use the same distance test);
//! - in the sheared seed cells (the list rebuilt for the particles' departures from a
//!   shear flow fitted at each build, the filter testing only the listed pairs that can
//!   have closed), the force pass's contacts are the touching pairs of an O(N²) search
//!   after every step: exact equality of the pair sets;
//! - a sliding contact's stored shear force is bitwise identical, step by step, with and
//!   without a forced rebuild and random reorder of all particles in the middle of the
//!   contact (history is keyed by particle ids and the law is symmetric under i ↔ j).

use std::collections::BTreeSet;

mod common;
use common::random_packing;

use bagnold::engine::contact::material::Material;
use bagnold::engine::domain::Domain;
use bagnold::engine::neighbor::{morton_order, NeighborList};
use bagnold::engine::real::SimdReal;
use bagnold::engine::rng::Rng;
use bagnold::engine::sim::{SimConfig, Simulation};
use bagnold::engine::store::{Kind, ParticleInit, Particles};

fn brute_force(p: &Particles, dom: &Domain, skin: f64) -> BTreeSet<(u32, u32)> {
    let mut out = BTreeSet::new();
    let h = &p.hot();
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = dom.min_image([
                h.pos.x()[j] - h.pos.x()[i],
                h.pos.y()[j] - h.pos.y()[i],
                h.pos.z()[j] - h.pos.z()[i],
            ]);
            let cut = p.cold().radius[i] + p.cold().radius[j] + skin;
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                out.insert((i as u32, j as u32));
            }
        }
    }
    out
}

#[test]
fn verlet_list_equals_brute_force() {
    let l = 0.36;
    for (seed, periodic) in [
        (1, [true, true, true]),
        (2, [true, true, false]),
        (3, [false, false, false]),
        (4, [false, true, true]),
    ] {
        for skin in [0.0, 0.006, 0.02] {
            let mut p = random_packing(1500, l, seed);
            // A few kinematic particles: their pairs with each other are left out.
            for i in (0..p.len()).step_by(7) {
                p.cold_mut().kind[i] = Kind::Kinematic;
            }
            let dom = Domain::new([0.0; 3], [l; 3], periodic).unwrap();
            let unsorted = p.clone();
            let order = morton_order(&p.hot().pos, &p.cold().radius, &dom, skin).unwrap();
            p.permute(&order);
            // Row order (the lanes load runs of particles) and any other order (the
            // general path): each list holds exactly the brute-force pairs.
            for (what, p) in [("row order", &p), ("unsorted", &unsorted)] {
                let lists = [
                    build::<SimdReal>(p, &dom, skin, usize::MAX),
                    build::<f64>(p, &dom, skin, usize::MAX),
                    build::<SimdReal>(p, &dom, skin, 0),
                ];
                let nl = &lists[0];
                for other in &lists[1..] {
                    assert_eq!((&nl.i, &nl.j), (&other.i, &other.j), "{what}: paths differ");
                }
                let got: BTreeSet<(u32, u32)> =
                    nl.i.iter()
                        .zip(&nl.j)
                        .map(|(&a, &b)| (a.min(b), a.max(b)))
                        .collect();
                assert_eq!(got.len(), nl.len(), "duplicate pairs");
                let want: BTreeSet<(u32, u32)> = brute_force(p, &dom, skin)
                    .into_iter()
                    .filter(|&(a, b)| {
                        p.cold().kind[a as usize] != Kind::Kinematic
                            || p.cold().kind[b as usize] != Kind::Kinematic
                    })
                    .collect();
                assert!(!want.is_empty());
                assert_eq!(got, want, "{what}: periodic {periodic:?} skin {skin}");
            }
        }
    }
}

fn build<L: bagnold::engine::real::Real>(
    p: &Particles,
    dom: &Domain,
    skin: f64,
    parallel_min: usize,
) -> NeighborList {
    let mut nl = NeighborList::new(skin);
    nl.build::<L>(
        &p.hot().pos,
        &p.cold().radius,
        &p.cold().kind,
        dom,
        parallel_min,
    )
    .unwrap();
    nl
}

/// A periodic box only two cells wide, where forward and backward neighbour cells
/// coincide and the list must fall back to the full stencil without double counting.
#[test]
fn two_cell_periodic_box_equals_brute_force() {
    let (l, skin) = (0.14, 0.006);
    let p = random_packing(120, l, 7);
    let dom = Domain::new([0.0; 3], [l; 3], [true; 3]).unwrap();
    let mut nl = NeighborList::new(skin);
    nl.build::<SimdReal>(
        &p.hot().pos,
        &p.cold().radius,
        &p.cold().kind,
        &dom,
        usize::MAX,
    )
    .unwrap();
    let got: BTreeSet<(u32, u32)> =
        nl.i.iter()
            .zip(&nl.j)
            .map(|(&a, &b)| (a.min(b), a.max(b)))
            .collect();
    assert_eq!(got.len(), nl.len(), "duplicate pairs");
    assert_eq!(got, brute_force(&p, &dom, skin));
}

#[test]
fn too_small_periodic_box_is_refused() {
    let p = random_packing(10, 0.05, 4);
    let dom = Domain::new([0.0; 3], [0.05; 3], [true; 3]).unwrap();
    let mut nl = NeighborList::new(0.006);
    let err = nl
        .build::<SimdReal>(
            &p.hot().pos,
            &p.cold().radius,
            &p.cold().kind,
            &dom,
            usize::MAX,
        )
        .unwrap_err();
    assert!(
        err.to_string().contains("twice the interaction range"),
        "{err}"
    );
}

/// Two spheres in a sliding oblique contact plus spectators, ids 0 and 1 colliding.
fn sliding_scene() -> Simulation {
    let mut p = Particles::new();
    let r = 0.02;
    let base = ParticleInit {
        pos: [0.0; 3],
        vel: [0.0; 3],
        omega: [0.0; 3],
        radius: r,
        density: 1095.0,
        kind: Kind::Free,
        material: 0,
        group: 0,
    };
    p.push(ParticleInit {
        pos: [0.1, 0.1, 0.1 + 2.0 * r + 1e-6],
        vel: [3.0, 1.0, -0.3], // tan θ = 10.5 > 3.5μ(1+ε): slides throughout
        omega: [0.0, 5.0, 0.0],
        ..base
    });
    p.push(ParticleInit {
        pos: [0.1, 0.1, 0.1],
        ..base
    });
    let mut rng = Rng::new(8);
    for k in 0..30 {
        p.push(ParticleInit {
            pos: [
                0.25 + 0.05 * (k % 5) as f64,
                0.2 + 0.05 * (k / 5) as f64,
                0.3 + rng.range(0.0, 0.01),
            ],
            ..base
        });
    }
    let mat = Material::seed_polystyrene();
    let mut cfg = SimConfig::new(2e-6, 0.004);
    cfg.morton_reorder = true;
    let dom = Domain::new([0.0; 3], [0.5; 3], [true, true, false]).unwrap();
    Simulation::new(p, dom, vec![mat], vec![], cfg).unwrap()
}

#[test]
fn history_survives_rebuild_and_reorder_bitwise() {
    let mut a = sliding_scene();
    let mut b = sliding_scene();
    let mut rng = Rng::new(99);
    let mut in_contact_steps = 0;
    let mut reordered = false;
    for step in 0..400 {
        a.step().unwrap();
        b.step().unwrap();
        let ha = a.shear_history(0, 1).unwrap();
        let hb = b.shear_history(0, 1).unwrap();
        assert_eq!(ha, hb, "step {step}");
        if ha != [0.0; 3] {
            in_contact_steps += 1;
            if in_contact_steps == 40 {
                let order = rng.permutation(b.particles().len());
                b.apply_order(&order);
                b.rebuild().unwrap();
                reordered = true;
                assert_eq!(b.shear_history(0, 1).unwrap(), ha);
            }
        }
    }
    assert!(reordered && in_contact_steps > 60, "{in_contact_steps}");
    // The contact slid (the issue asks for a sliding contact).
    let ia = a.index_of(0).unwrap();
    assert!(a.particles().hot().omega.get(ia) != [0.0, 5.0, 0.0]);
}

/// The pairs that touch now, by the O(N²) minimum-image search with no skin (the filter's
/// test, `within::near` with no margin), pairs of two kinematic particles left out as the
/// list leaves them out.
fn touching_brute_force(sim: &Simulation) -> BTreeSet<(u32, u32)> {
    let (p, kind) = (sim.particles(), &sim.particles().cold().kind);
    brute_force(p, sim.domain(), 0.0)
        .into_iter()
        .filter(|&(i, j)| {
            !(kind[i as usize] == Kind::Kinematic && kind[j as usize] == Kind::Kinematic)
        })
        .collect()
}

/// In the sheared seed cells, the list is rebuilt only when the particles' departures
/// from a fitted shear flow may have brought an unlisted pair into contact, and the filter
/// tests only the listed pairs the motion since the build can have closed: the force
/// pass's contacts are every touching pair all the same. Checked against the O(N²) search
/// after every step through 1 500 steps of each seed cell (≈ 55 rebuilds in the
/// collisional one, ≈ 4 list lifetimes of the dense one); exact equality of the pair sets.
#[test]
fn sheared_cells_contacts_are_every_touching_pair() {
    for scene in ["seed-collisional", "seed-dense"] {
        let mut cell = bagnold::shear::bench::prepare(scene).unwrap();
        cell.sim_mut().record_contacts = true;
        let builds = cell.sim().neighbor_builds();
        for step in 0..1500 {
            cell.step().unwrap();
            let sim = cell.sim();
            let found: BTreeSet<(u32, u32)> = sim
                .contacts()
                .iter()
                .map(|c| (c.i.min(c.j), c.i.max(c.j)))
                .collect();
            let want = touching_brute_force(sim);
            assert_eq!(
                found.len(),
                sim.contacts().len(),
                "{scene} step {step}: a pair twice"
            );
            assert!(
                found == want,
                "{scene} step {step}: missed {:?}, extra {:?}",
                want.difference(&found).collect::<Vec<_>>(),
                found.difference(&want).collect::<Vec<_>>()
            );
        }
        let rebuilt = cell.sim().neighbor_builds() - builds;
        assert!(rebuilt >= 2, "{scene}: {rebuilt} rebuilds in 1 500 steps");
        eprintln!("{scene}: {rebuilt} rebuilds in 1 500 steps");
    }
}
