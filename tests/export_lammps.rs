//! `bagnold export`: a shear cell written as a LAMMPS data file reads back as the same
//! particles.
//!
//! Contract: the file, parsed here independently of the writer (the LAMMPS
//! `atom_style sphere` layout: a header with the atom and type counts and the box, then
//! `Atoms # sphere` rows of id type diameter density x y z and `Velocities` rows of
//! id vx vy vz wx wy wz), holds every particle once, by id, with the platform groups as
//! types 2 and 3; positions, diameters, velocities and spins equal bagnold's bit for bit
//! (the writer prints the shortest form that reads back to the same f64); the mass LAMMPS
//! will compute, (π/6) d³ ρ, equals bagnold's (4/3) π r³ ρ to 4 ulp (the two orders of
//! the same product); the box holds every particle and is the cell periodically in x, y.

use std::collections::BTreeMap;
use std::process::Command;

use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec, BOTTOM, FLOW, TOP};
use bagnold::shear::export::lammps_data;

struct Atom {
    kind: u8,
    diameter: f64,
    density: f64,
    pos: [f64; 3],
    vel: [f64; 6],
}

struct Data {
    atoms: usize,
    types: usize,
    bounds: [[f64; 2]; 3],
    by_id: BTreeMap<u32, Atom>,
}

fn parse(text: &str) -> Data {
    let mut lines = text.lines().skip(1);
    let (mut atoms, mut types) = (0, 0);
    let mut bounds = [[0.0; 2]; 3];
    let mut by_id = BTreeMap::new();
    let num = |s: &str| s.parse::<f64>().unwrap_or_else(|e| panic!("{s}: {e}"));
    while let Some(line) = lines.next() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            [n, "atoms"] => atoms = n.parse().unwrap(),
            [n, "atom", "types"] => types = n.parse().unwrap(),
            [lo, hi, a, _] if a.len() == 3 && a.ends_with("lo") => {
                let k = (a.as_bytes()[0] - b'x') as usize;
                bounds[k] = [num(lo), num(hi)];
            }
            ["Atoms", "#", "sphere"] | ["Velocities"] => {
                let velocities = w[0] == "Velocities";
                assert_eq!(lines.next(), Some(""), "a blank line after {}", w[0]);
                for _ in 0..atoms {
                    let f: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
                    let id: u32 = f[0].parse().unwrap();
                    if velocities {
                        assert_eq!(f.len(), 7, "{f:?}");
                        let a: &mut Atom = by_id.get_mut(&id).expect("velocity of an atom");
                        a.vel = std::array::from_fn(|k| num(f[1 + k]));
                    } else {
                        assert_eq!(f.len(), 7, "{f:?}");
                        let atom = Atom {
                            kind: f[1].parse().unwrap(),
                            diameter: num(f[2]),
                            density: num(f[3]),
                            pos: [num(f[4]), num(f[5]), num(f[6])],
                            vel: [f64::NAN; 6],
                        };
                        assert!(by_id.insert(id, atom).is_none(), "atom {id} twice");
                    }
                }
            }
            _ => {}
        }
    }
    Data {
        atoms,
        types,
        bounds,
        by_id,
    }
}

fn check(cell: &ShearCell, text: &str) {
    let data = parse(text);
    let p = &cell.sim().particles();
    assert_eq!(data.atoms, p.len());
    assert_eq!(data.by_id.len(), p.len());
    assert_eq!(data.types, 3);
    assert_eq!(data.bounds[0], [0.0, cell.lx()]);
    assert_eq!(data.bounds[1], [0.0, cell.ly()]);
    let mut per_type = [0usize; 4];
    for i in 0..p.len() {
        let a = &data.by_id[&(p.cold().id[i] + 1)];
        let want = match p.cold().group[i] {
            FLOW => 1,
            BOTTOM => 2,
            TOP => 3,
            g => panic!("group {g}"),
        };
        assert_eq!(a.kind, want, "type of id {}", p.cold().id[i]);
        per_type[a.kind as usize] += 1;
        assert_eq!(a.diameter.to_bits(), (2.0 * p.cold().radius[i]).to_bits());
        let bits = |v: [f64; 3]| v.map(f64::to_bits);
        assert_eq!(
            bits(a.pos),
            bits(p.hot().pos.get(i)),
            "position of id {}",
            p.cold().id[i]
        );
        assert_eq!(a.vel[..3], p.hot().vel.get(i)[..]);
        assert_eq!(a.vel[3..], p.hot().omega.get(i)[..]);
        let lammps_mass = std::f64::consts::PI / 6.0 * a.diameter.powi(3) * a.density;
        let m = p.cold().mass[i];
        assert!(
            ((lammps_mass - m) / m).abs() <= 4.0 * f64::EPSILON,
            "mass of id {}: {lammps_mass} against {m}",
            p.cold().id[i]
        );
        for k in 0..3 {
            let [lo, hi] = data.bounds[k];
            assert!(
                lo <= a.pos[k] && a.pos[k] <= hi,
                "id {} outside the box",
                p.cold().id[i]
            );
        }
    }
    let platform = 9 * 9;
    assert_eq!(per_type[1..], [p.len() - 2 * platform, platform, platform]);
}

#[test]
fn a_running_cell_reads_back_as_the_same_particles() {
    let mut cell = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
    // Moving, spinning and reordered by the Morton sort: ids no longer follow indices.
    cell.run(400).unwrap();
    cell.sim_mut().rebuild().unwrap();
    assert!(
        (0..cell.sim().particles().len()).any(|i| cell.sim().particles().cold().id[i] != i as u32)
    );
    let text = lammps_data(&cell, "test").unwrap();
    check(&cell, &text);
}

#[test]
fn the_command_writes_a_profile_s_packing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("seed.data");
    let out = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(["export", "profiles/seed-dense.toml", "--lammps-data"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let profile = bagnold::shear::profile::load("profiles/seed-dense.toml".as_ref(), &[]).unwrap();
    let cell = ShearCell::new(&profile.cell_spec()).unwrap();
    check(&cell, &std::fs::read_to_string(&file).unwrap());
    let bad = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(["export", "no-such-scene", "--lammps-data"])
        .arg(dir.path().join("x.data"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        msg.contains("SOURCE") && msg.contains("no-such-scene"),
        "{msg}"
    );
    assert!(!dir.path().join("x.data").exists());
}
