//! A shear cell's state as a LAMMPS data file (`atom_style sphere`, SI units), so that
//! LAMMPS can start from exactly the particles bagnold runs (`bagnold export`).
//!
//! Atom types: 1 the flow, 2 the bottom platform, 3 the top platform (the types the peer
//! inputs in `benches/peers/lammps/` group by). Atom ids are bagnold's stable ids + 1, in
//! id order. The box is periodic in x and y over the cell, and in z spans the particles
//! with one diameter to spare (the peers use `boundary p p f`). Every number is written
//! in the shortest form that reads back to the same `f64`, so positions, diameters,
//! densities and velocities cross over exactly; LAMMPS computes each mass from its
//! diameter and density, (π/6) d³ ρ, as bagnold does from its radius.

use std::fmt::Write;

use crate::error::{Error, Result};
use crate::scene::shear_cell::{ShearCell, BOTTOM, FLOW, TOP};

/// The LAMMPS type of a bagnold group.
fn atom_type(group: u16) -> Result<u8> {
    match group {
        FLOW => Ok(1),
        BOTTOM => Ok(2),
        TOP => Ok(3),
        g => Err(Error::invalid(
            "particle group",
            g,
            "flow (0), bottom platform (1) or top platform (2)",
        )),
    }
}

/// The cell as a LAMMPS data file: header, box, `Atoms # sphere` (id type diameter
/// density x y z) and `Velocities` (id vx vy vz wx wy wz).
pub fn lammps_data(cell: &ShearCell, title: &str) -> Result<String> {
    let p = &cell.sim.particles;
    let (h, c) = (&p.hot, &p.cold);
    let mut by_id: Vec<usize> = (0..p.len()).collect();
    by_id.sort_by_key(|&i| c.id[i]);
    let (mut zlo, mut zhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &z in &h.pos.z {
        zlo = zlo.min(z);
        zhi = zhi.max(z);
    }
    let d = cell.spec.d_m;
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(s, "{}", title.replace('\n', " "));
    let _ = writeln!(s);
    let _ = writeln!(s, "{} atoms", p.len());
    let _ = writeln!(s, "3 atom types");
    let _ = writeln!(s);
    let _ = writeln!(s, "0 {:e} xlo xhi", cell.lx);
    let _ = writeln!(s, "0 {:e} ylo yhi", cell.ly);
    let _ = writeln!(s, "{:e} {:e} zlo zhi", zlo - d, zhi + d);
    let _ = writeln!(s);
    let _ = writeln!(s, "Atoms # sphere");
    let _ = writeln!(s);
    for &i in &by_id {
        let density = cell.sim.materials[c.material[i] as usize].density_kg_m3;
        let x = h.pos.get(i);
        let _ = writeln!(
            s,
            "{} {} {:e} {:e} {:e} {:e} {:e}",
            c.id[i] + 1,
            atom_type(c.group[i])?,
            2.0 * c.radius[i],
            density,
            x[0],
            x[1],
            x[2]
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "Velocities");
    let _ = writeln!(s);
    for &i in &by_id {
        let (v, w) = (h.vel.get(i), h.omega.get(i));
        let _ = writeln!(
            s,
            "{} {:e} {:e} {:e} {:e} {:e} {:e}",
            c.id[i] + 1,
            v[0],
            v[1],
            v[2],
            w[0],
            w[1],
            w[2]
        );
    }
    Ok(s)
}
