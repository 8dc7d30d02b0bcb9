//! Golden forces: the per-particle forces and torques of a fixed scene, against a committed
//! file (`tests/golden/forces.csv`), as LAMMPS's unit tests hold each pair style to its
//! reference YAML.
//!
//! Invariant: the forces and torques a fixed state produces, particle by particle (by
//! stable id, `particles.cold.id`, never by index: particles are reordered at rebuilds),
//! do not change unless the physics does. The scene exercises every part of the law at
//! once: Hertz normal force, Mindlin shear spring with stored history (rotated into the
//! contact plane, remapped across a forced rebuild with Morton reorder), contacts that
//! stick and contacts at the Coulomb limit, normal and tangential dashpots, four radii,
//! two particle materials (three unlike particle–particle coefficient sets), a row of
//! kinematic platform particles moving through free ones, a moving rigid flat wall,
//! rotation and gravity. `the_scene_covers_every_part_of_the_law` proves each from the
//! simulation's state rather than asserting it.
//!
//! Tolerance: each component within 1e-12 of the particle's *term scale*, the sum of the
//! magnitudes of the terms added into it (for a force: Σ|F_c| over its contacts, walls
//! included, plus m|g|; for a torque: Σ|arm_c × F_c|), written to the file beside the
//! components. Why: a change of pair order (Morton reorder, another thread split, another
//! neighbour-list layout, pairs stored as (j, i)) changes only the order of each
//! particle's sum — the law is exactly antisymmetric in i and j — and each addition's
//! rounding is at most 1.1e-16 of that scale, so a reordered sum of a particle's few
//! contacts moves by a few e-16 of it, and the trajectory over 40 steps by no more:
//! measured 3.4e-16 for a random relabelling of all particles. 1e-12 admits any order
//! with a margin of 1e3. Scaling by the net force instead would fail a particle whose
//! contact forces nearly cancel; scaling by the scene's largest force would let a weakly
//! loaded particle drift. Any change of the law shows far above it: 1e-9 relative on one
//! material's friction or restitution moves components by 4e-10 and 1.4e-9 of their scale
//! (`a_perturbed_law_does_not_match` asks for more than 100 times the tolerance). The
//! scene is built, and the engine computes (β by RK4 and bisection), with + − × ÷ √ only,
//! no libm, so the file does not depend on the platform's libm.
//!
//! Paths: the default, the scalar reference forced (`config.simd = false`), a 2-thread
//! rayon pool with every parallel pass forced (`config.parallel_min = 1`), and a random
//! relabelling of all particles with the Morton reorder off (another pair order, another
//! i/j orientation of pairs) — all against the same file.
//!
//! Regenerate (only for an intended change of the physics; say which in the commit):
//! `BAGNOLD_BLESS=1 cargo test --release --test golden_forces` rewrites the file (a temp
//! file renamed over it) from the default path, then checks the other paths against it.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::PathBuf;

use bagnold::engine::contact::material::{Damping, Material};
use bagnold::engine::domain::Domain;
use bagnold::engine::real::{add, cross, dot, norm, scale, sub};
use bagnold::engine::rng::Rng;
use bagnold::engine::sim::{SimConfig, Simulation, Wall};
use bagnold::engine::store::{Kind, ParticleInit, Particles};

/// Time step (s): ≥ 75 steps per period of the stiffest contact in the scene.
const DT: f64 = 5e-7;
const STEPS: u64 = 40;
/// A forced rebuild (Morton reorder, history remap) before this step.
const REBUILD_AT: u64 = 20;
const SKIN: f64 = 1e-3;
const GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];
const RADII: [f64; 4] = [0.008, 0.011, 0.014, 0.018];
const FREE: usize = 60;
const PLATFORM: usize = 6;
const PLATFORM_VEL: [f64; 3] = [0.25, 0.0, -0.02];
const PLATFORM_SPIN: [f64; 3] = [0.0, 3.0, 0.0];
const WALL_VEL: [f64; 3] = [-0.6, 0.3, 0.0];
/// Largest initial overlap, as a fraction of the smaller radius.
const CAP: f64 = 0.03;
const TOL: f64 = 1e-12;
const COMPONENTS: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/forces.csv")
}

/// A change to the law for the negative check: one material's coefficient × (1 + 1e-9).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Perturb {
    None,
    Friction,
    Restitution,
}

/// How the same scene is run.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Path {
    Default,
    Scalar,
    TwoThreads,
    Relabelled,
}

/// Material 0: the seed polystyrene; 1: a stiffer, less frictional, more elastic one;
/// 2: the rigid wall (its own friction and restitution).
fn materials(p: Perturb) -> Vec<Material> {
    let mut soft = Material::seed_polystyrene();
    match p {
        Perturb::None => {}
        Perturb::Friction => soft.friction *= 1.0 + 1e-9,
        Perturb::Restitution => soft.restitution *= 1.0 + 1e-9,
    }
    let stiff = Material {
        young_pa: 1.2e10,
        poisson: 0.25,
        density_kg_m3: 2500.0,
        friction: 0.35,
        restitution: 0.9,
        damping: Damping::Restitution,
        rigid: false,
    };
    let wall = Material {
        friction: 0.45,
        restitution: 0.8,
        rigid: true,
        ..stiff
    };
    vec![soft, stiff, wall]
}

/// The wall: the plane z = 0, sliding in its own plane.
fn walls() -> Vec<Wall> {
    vec![Wall {
        point: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
        velocity: WALL_VEL,
        material: 2,
    }]
}

/// The packing: a row of kinematic platform particles (z = 0.062, moving), then free
/// particles grown one by one, each placed overlapping the wall, one random earlier
/// particle or two of them, by up to `CAP` of the smaller radius, and rejected if it
/// overlaps anything more.
/// Random velocities and spins. Exact arithmetic only (no libm).
fn scene() -> Particles {
    let mats = materials(Perturb::None);
    let mut rng = Rng::new(0x601d_f02c);
    let mut p = Particles::new();
    let mut placed: Vec<([f64; 3], f64)> = Vec::new();
    for k in 0..PLATFORM {
        let pos = [0.03 * k as f64, 0.0, 0.062];
        p.push(ParticleInit {
            pos,
            vel: PLATFORM_VEL,
            omega: PLATFORM_SPIN,
            radius: 0.014,
            density: mats[1].density_kg_m3,
            kind: Kind::Kinematic,
            material: 1,
            group: 1,
        });
        placed.push((pos, 0.014));
    }
    let mut attempts = 0;
    while p.len() < PLATFORM + FREE {
        attempts += 1;
        assert!(attempts < 1_000_000, "packing did not grow");
        let r = RADII[rng.below(RADII.len())];
        let choice = rng.uniform();
        let pos = if choice < 0.15 {
            // Touching the wall.
            let delta = CAP * r * rng.range(0.05, 1.0);
            [rng.range(-0.02, 0.17), rng.range(-0.04, 0.04), r - delta]
        } else if choice < 0.45 {
            // Touching one earlier particle, in a random direction.
            let (xa, ra) = placed[rng.below(placed.len())];
            let da = r + ra - CAP * r.min(ra) * rng.range(0.05, 1.0);
            add(xa, scale(unit(&mut rng), da))
        } else {
            // Touching two earlier particles: a random point of the circle where the two
            // spheres of contact distances meet.
            let (xa, ra) = placed[rng.below(placed.len())];
            let (xb, rb) = placed[rng.below(placed.len())];
            let da = r + ra - CAP * r.min(ra) * rng.range(0.05, 1.0);
            let db = r + rb - CAP * r.min(rb) * rng.range(0.05, 1.0);
            let ab = sub(xb, xa);
            let d = norm(ab);
            if !(d > (da - db).abs() && d < da + db) {
                continue;
            }
            let e = scale(ab, 1.0 / d);
            let a = (d * d + da * da - db * db) / (2.0 * d);
            let h = (da * da - a * a).sqrt();
            let u = unit(&mut rng);
            let perp = sub(u, scale(e, dot(u, e)));
            let lp = norm(perp);
            if lp < 0.1 {
                continue;
            }
            add(add(xa, scale(e, a)), scale(perp, h / lp))
        };
        let inside = pos[0] > -0.04 && pos[0] < 0.19 && pos[1].abs() < 0.05 && pos[2] < 0.08;
        let wall_ok = r - pos[2] <= CAP * r;
        let pairs_ok = placed.iter().all(|&(x, rx)| {
            let d = sub(pos, x);
            let gap = norm(d) - (r + rx);
            gap > -CAP * r.min(rx)
        });
        if !(inside && wall_ok && pairs_ok) {
            continue;
        }
        let material = rng.below(2) as u16;
        let v = [
            rng.range(-0.4, 0.4),
            rng.range(-0.4, 0.4),
            rng.range(-0.4, 0.4),
        ];
        let w = [
            rng.range(-40.0, 40.0),
            rng.range(-40.0, 40.0),
            rng.range(-40.0, 40.0),
        ];
        p.push(ParticleInit {
            pos,
            vel: v,
            omega: w,
            radius: r,
            density: mats[material as usize].density_kg_m3,
            kind: Kind::Free,
            material,
            group: 0,
        });
        placed.push((pos, r));
    }
    p
}

/// A uniform random direction: rejection from the cube, normalised with √.
fn unit(rng: &mut Rng) -> [f64; 3] {
    loop {
        let u = [
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        ];
        let l2 = dot(u, u);
        if l2 > 0.01 && l2 <= 1.0 {
            return scale(u, 1.0 / l2.sqrt());
        }
    }
}

/// Run the scene on `path`: `STEPS` steps, a forced rebuild before step `REBUILD_AT`,
/// contact records in the last force pass.
fn run(path: Path, perturb: Perturb) -> Simulation {
    let mut cfg = SimConfig::new(DT, SKIN);
    cfg.gravity = Some(GRAVITY);
    match path {
        Path::Default => {}
        Path::Scalar => cfg.simd = false,
        Path::TwoThreads => cfg.parallel_min = 1,
        Path::Relabelled => cfg.morton_reorder = false,
    }
    let go = move || {
        let particles = scene();
        let n = particles.len();
        let mut sim =
            Simulation::new(particles, Domain::open(), materials(perturb), walls(), cfg).unwrap();
        if path == Path::Relabelled {
            sim.apply_order(&Rng::new(99).permutation(n));
            sim.rebuild().unwrap();
        }
        for s in 1..=STEPS {
            if s == REBUILD_AT {
                sim.rebuild().unwrap();
            }
            sim.set_record_contacts(s == STEPS);
            sim.step().unwrap();
        }
        sim
    };
    if path == Path::TwoThreads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(go)
    } else {
        go()
    }
}

/// One particle's line of the golden file.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Row {
    /// fx fy fz tx ty tz.
    v: [f64; 6],
    f_scale: f64,
    t_scale: f64,
}

/// Forces, torques and term scales by particle id, from the last force pass.
fn rows(sim: &Simulation) -> Vec<Row> {
    let (h, c) = (&sim.particles().hot(), &sim.particles().cold());
    let n = sim.particles().len();
    assert!(
        !sim.contacts().is_empty(),
        "the last pass records its contacts"
    );
    let (mut fs, mut ts) = (vec![0.0; n], vec![0.0; n]);
    for rec in sim.contacts() {
        let i = rec.i as usize;
        let fm = norm(rec.force);
        // Torque arms: contact point − centre (for j via the branch x_i − x_j).
        let arm_i = sub(rec.point, h.pos.get(i));
        fs[i] += fm;
        ts[i] += norm(cross(arm_i, rec.force));
        if (rec.j as usize) < n {
            let j = rec.j as usize;
            fs[j] += fm;
            ts[j] += norm(cross(add(arm_i, rec.branch), rec.force));
        }
    }
    let mut out = vec![None; n];
    for i in 0..n {
        let (f, t) = (h.force.get(i), h.torque.get(i));
        if c.kind[i] == Kind::Free {
            fs[i] += c.mass[i] * norm(GRAVITY);
        }
        let id = c.id[i] as usize;
        assert!(out[id].is_none(), "duplicate id {id}");
        out[id] = Some(Row {
            v: [f[0], f[1], f[2], t[0], t[1], t[2]],
            f_scale: fs[i],
            t_scale: ts[i],
        });
    }
    out.into_iter().map(|r| r.expect("every id")).collect()
}

/// Contacts of the last force pass, classified from the simulation's state.
#[derive(Debug, Default)]
struct Coverage {
    pair: usize,
    /// |stored shear| = μ Fn,elastic (to 1e-12): at the Coulomb limit.
    sliding: usize,
    /// |stored shear| < (1 − 1e-6) μ Fn,elastic.
    sticking: usize,
    unclear: usize,
    kinematic_free: usize,
    kinematic_free_sliding: usize,
    wall: usize,
    /// Tangential force = μ Fn,elastic (to 1e-9): the shear dashpot is off while sliding,
    /// so a sliding wall contact's tangential force is exactly the limit.
    wall_sliding: usize,
    material_pairs: BTreeSet<(u16, u16)>,
    radii: usize,
    /// Particles with at least three contacts (walls included): those whose sum a change
    /// of pair order can reorder (a sum of two terms is exact in either order).
    multi_contact: usize,
    max_contacts: usize,
}

fn coverage(sim: &Simulation) -> Coverage {
    let (h, c) = (&sim.particles().hot(), &sim.particles().cold());
    let table = sim.pair_table();
    let mut cov = Coverage::default();
    let (pairs, states) = sim.contact_history();
    for (s, &k) in pairs.iter().enumerate() {
        let (i, j) = (
            sim.neighbor_list().i[k as usize] as usize,
            sim.neighbor_list().j[k as usize] as usize,
        );
        // The law's own arithmetic for the elastic normal force (paper Eq. 1a, 2a).
        let d = sim.domain().min_image(sub(h.pos.get(i), h.pos.get(j)));
        let rsum = c.radius[i] + c.radius[j];
        let overlap = rsum - dot(d, d).sqrt();
        assert!(overlap > 0.0, "a contact in the history touches");
        let r_eff = c.radius[i] * c.radius[j] / rsum;
        let co = table.get(c.material[i], c.material[j]);
        let fn_el = co.k_hertz * (r_eff * overlap).sqrt() * overlap;
        let ratio = norm(states.shear.get(s)) / (co.mu * fn_el);
        assert!(
            ratio <= 1.0 + 1e-12,
            "stored shear above the Coulomb limit: {ratio}"
        );
        let sliding = ratio >= 1.0 - 1e-12;
        cov.pair += 1;
        if sliding {
            cov.sliding += 1;
        } else if ratio < 1.0 - 1e-6 {
            cov.sticking += 1;
        } else {
            cov.unclear += 1;
        }
        if c.kind[i] != c.kind[j] {
            cov.kinematic_free += 1;
            cov.kinematic_free_sliding += sliding as usize;
        }
        let (a, b) = (c.material[i], c.material[j]);
        cov.material_pairs.insert((a.min(b), a.max(b)));
    }
    let n = sim.particles().len();
    for rec in sim.contacts().iter().filter(|r| r.j as usize >= n) {
        let w = &sim.walls()[(u32::MAX - rec.j) as usize];
        let i = rec.i as usize;
        let r = c.radius[i];
        let overlap = r - dot(sub(h.pos.get(i), w.point), w.normal);
        let co = table.get(c.material[i], w.material);
        let fn_el = co.k_hertz * (r * overlap).sqrt() * overlap;
        let ft = sub(rec.force, scale(w.normal, dot(rec.force, w.normal)));
        cov.wall += 1;
        if (norm(ft) / (co.mu * fn_el) - 1.0).abs() < 1e-9 {
            cov.wall_sliding += 1;
        }
        cov.material_pairs.insert((c.material[i], w.material));
    }
    let mut per = vec![0usize; n];
    for rec in sim.contacts() {
        per[rec.i as usize] += 1;
        if (rec.j as usize) < n {
            per[rec.j as usize] += 1;
        }
    }
    cov.multi_contact = per.iter().filter(|&&k| k >= 3).count();
    cov.max_contacts = per.iter().copied().max().unwrap_or(0);
    let mut radii: Vec<u64> = c.radius.iter().map(|r| r.to_bits()).collect();
    radii.sort_unstable();
    radii.dedup();
    cov.radii = radii.len();
    cov
}

fn header(sim: &Simulation, cov: &Coverage) -> String {
    let mut s = String::new();
    let kin = sim.kinematic().len();
    let lines = [
        "bagnold golden forces, written by tests/golden_forces.rs: do not edit by hand."
            .to_string(),
        format!(
            "Scene: {} particles ({} free, {kin} kinematic platform), radii {RADII:?} m, \
             materials 0 polystyrene / 1 stiff, rigid wall (material 2) z = 0 moving {WALL_VEL:?} m/s,",
            sim.particles().len(),
            sim.particles().len() - kin,
        ),
        format!(
            "  friction, damping, rotation, gravity on; dt {DT:e} s, {STEPS} steps, forced \
             rebuild before step {REBUILD_AT}. Last pass: {} pair contacts ({} sliding, {} \
             sticking, {} kinematic-free), {} wall contacts ({} sliding).",
            cov.pair, cov.sliding, cov.sticking, cov.kinematic_free, cov.wall, cov.wall_sliding
        ),
        "Regenerate (only for an intended change of the physics; say which in the commit):"
            .to_string(),
        "  BAGNOLD_BLESS=1 cargo test --release --test golden_forces".to_string(),
        "One row per particle id: force (N) and torque (N m) after the last step ({:.16e});"
            .to_string(),
        "f_scale, t_scale: sums of the magnitudes of the terms added into them; each component \
         must match within 1e-12 of its scale."
            .to_string(),
    ];
    for l in lines {
        writeln!(s, "# {l}").unwrap();
    }
    s.push_str("id,fx,fy,fz,tx,ty,tz,f_scale,t_scale\n");
    s
}

/// Write the golden file atomically: a temp file beside it, renamed over it.
fn bless(sim: &Simulation, rows: &[Row]) {
    let mut s = header(sim, &coverage(sim));
    for (id, r) in rows.iter().enumerate() {
        write!(s, "{id}").unwrap();
        for x in r.v {
            write!(s, ",{x:.16e}").unwrap();
        }
        writeln!(s, ",{:.6e},{:.6e}", r.f_scale, r.t_scale).unwrap();
    }
    let path = golden_path();
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let tmp = path.with_extension(format!("csv.tmp{}", std::process::id()));
    std::fs::write(&tmp, s).unwrap();
    std::fs::rename(&tmp, &path).unwrap();
}

fn read_golden() -> Vec<Row> {
    let path = golden_path();
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; write it with BAGNOLD_BLESS=1 cargo test --release --test golden_forces",
            path.display()
        )
    });
    let mut rows = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.starts_with("id,") || line.trim().is_empty() {
            continue;
        }
        let f: Vec<f64> = line
            .split(',')
            .map(|x| {
                x.trim()
                    .parse()
                    .unwrap_or_else(|e| panic!("line {}: {e}", ln + 1))
            })
            .collect();
        assert_eq!(f.len(), 9, "line {}: 9 fields", ln + 1);
        assert_eq!(
            f[0] as usize,
            rows.len(),
            "line {}: ids in order from 0",
            ln + 1
        );
        rows.push(Row {
            v: [f[1], f[2], f[3], f[4], f[5], f[6]],
            f_scale: f[7],
            t_scale: f[8],
        });
    }
    rows
}

/// Every component's deviation against its tolerance: the mismatches (as report lines)
/// and the largest |got − expected| / scale.
fn compare(expected: &[Row], got: &[Row]) -> (Vec<String>, f64) {
    assert_eq!(expected.len(), got.len(), "particle count");
    let mut bad = Vec::new();
    let mut worst = 0.0f64;
    for (id, (e, g)) in expected.iter().zip(got).enumerate() {
        for (k, name) in COMPONENTS.iter().enumerate() {
            let s = if k < 3 { e.f_scale } else { e.t_scale };
            let diff = (g.v[k] - e.v[k]).abs();
            let rel = if diff == 0.0 { 0.0 } else { diff / s };
            worst = worst.max(rel);
            // Written so that a NaN fails.
            let within = diff <= TOL * s;
            if !within {
                bad.push(format!(
                    "id {id} {name}: expected {:.16e}, got {:.16e}, |diff|/scale {rel:.3e} \
                     (scale {s:.3e})",
                    e.v[k], g.v[k]
                ));
            }
        }
    }
    (bad, worst)
}

#[test]
fn forces_match_the_golden_file_on_every_path() {
    let sim = run(Path::Default, Perturb::None);
    let got = rows(&sim);
    if std::env::var_os("BAGNOLD_BLESS").is_some_and(|v| v == "1") {
        bless(&sim, &got);
        eprintln!("blessed {}", golden_path().display());
    }
    let golden = read_golden();
    for path in [
        Path::Default,
        Path::Scalar,
        Path::TwoThreads,
        Path::Relabelled,
    ] {
        let sim = run(path, Perturb::None);
        if path == Path::Relabelled {
            let ids = &sim.particles().cold().id;
            assert!(ids.windows(2).any(|w| w[0] > w[1]), "relabelled order");
        }
        let (bad, worst) = compare(&golden, &rows(&sim));
        eprintln!("{path:?}: largest |diff|/scale {worst:.3e}");
        assert!(
            bad.is_empty(),
            "{path:?}: {} of {} components off the golden file (tolerance {TOL:e} of the \
             term scale):\n{}",
            bad.len(),
            6 * golden.len(),
            bad[..bad.len().min(30)].join("\n")
        );
    }
}

#[test]
fn the_scene_covers_every_part_of_the_law() {
    let sim = run(Path::Default, Perturb::None);
    let cov = coverage(&sim);
    eprintln!("{cov:?}");
    assert!(sim.config().rotation && sim.config().parts.friction && sim.config().parts.damping);
    assert!(cov.radii >= 4, "{} radii", cov.radii);
    assert_eq!(
        cov.pair + cov.wall,
        sim.contacts().len(),
        "history and records agree"
    );
    assert_eq!(sim.contacts().len(), sim.stats().contacts);
    assert!(cov.multi_contact >= 5, "{cov:?}");
    assert!(cov.pair >= 40, "{} pair contacts", cov.pair);
    assert!(cov.sliding >= 5 && cov.sticking >= 5, "{cov:?}");
    assert_eq!(cov.unclear, 0, "every contact clearly sticks or slides");
    assert!(cov.kinematic_free >= 3, "{cov:?}");
    // A wall contact's tangential force is exactly μ Fn,elastic while it slides (no
    // shear dashpot then), so one off the limit sticks.
    assert!(
        cov.wall >= 3 && cov.wall_sliding >= 1 && cov.wall > cov.wall_sliding,
        "{cov:?}"
    );
    // Particle pairs 0–0, 0–1, 1–1, and the wall with both particle materials.
    let want: BTreeSet<(u16, u16)> = [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2)].into();
    assert_eq!(cov.material_pairs, want);
    let t = sim.pair_table();
    let (a, b, m) = (t.get(0, 0), t.get(1, 1), t.get(0, 1));
    assert!(a.mu != b.mu && m.mu != a.mu && m.mu != b.mu);
    assert!(a.beta != b.beta && m.beta != a.beta && m.beta != b.beta);
    assert!(a.e_star != b.e_star && m.e_star != a.e_star && m.e_star != b.e_star);
    // Both dashpots dissipated, in the last pass and over the run; friction slipped.
    assert!(sim.stats().damping_power_n > 0.0 && sim.stats().damping_power_t > 0.0);
    assert!(sim.ledger().damping_normal > 0.0 && sim.ledger().damping_tangential > 0.0);
    assert!(sim.ledger().friction_slip > 0.0);
    // The forced rebuild reordered the particles (the file is by id for that reason).
    let ids = &sim.particles().cold().id;
    assert!(
        ids.windows(2).any(|w| w[0] > w[1]),
        "Morton order is not the id order"
    );
    assert!(sim.neighbor_builds() >= 2);
    assert!(sim.stats().max_overlap_ratio < 0.06);
}

#[test]
fn a_perturbed_law_does_not_match() {
    // Against a fresh unperturbed run (the golden test holds that run to the file), so
    // blessing in parallel cannot race it.
    let reference = rows(&run(Path::Default, Perturb::None));
    for p in [Perturb::Friction, Perturb::Restitution] {
        let (bad, worst) = compare(&reference, &rows(&run(Path::Default, p)));
        eprintln!(
            "{p:?} x (1 + 1e-9): {} components off, largest |diff|/scale {worst:.3e}",
            bad.len()
        );
        assert!(
            worst > 100.0 * TOL,
            "{p:?}: a 1e-9 change of the law must show far above the tolerance ({worst:.3e})"
        );
    }
}
