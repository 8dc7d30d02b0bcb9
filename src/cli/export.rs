//! `bagnold export SOURCE --lammps-data FILE`: a prepared state for another engine.

use std::path::{Path, PathBuf};

use bagnold::io::write_atomic;
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::bench::{prepare, SCENES};
use bagnold::shear::export::lammps_data;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A benchmark scene (seed-dense, seed-collisional, tiled-100k: its prepared steady
    /// state) or a run profile (TOML: its fresh packing).
    source: String,
    /// Write the state as a LAMMPS data file (atom_style sphere; types 1 flow, 2 bottom
    /// platform, 3 top platform).
    #[arg(long, value_name = "FILE")]
    lammps_data: PathBuf,
    /// Override a profile value (repeatable; profiles only).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

pub fn run(a: Args) -> bagnold::Result<()> {
    let cell = if SCENES.contains(&a.source.as_str()) {
        if !a.set.is_empty() {
            return Err(bagnold::Error::invalid(
                "--set",
                a.set.join(" "),
                "nothing for a benchmark scene (overrides apply to profiles)",
            ));
        }
        prepare(&a.source)?
    } else if a.source.ends_with(".toml") || Path::new(&a.source).is_file() {
        let profile = bagnold::shear::profile::load(Path::new(&a.source), &a.set)?;
        ShearCell::new(&profile.cell_spec())?
    } else {
        return Err(bagnold::Error::invalid(
            "SOURCE",
            &a.source,
            "seed-dense, seed-collisional, tiled-100k or the path of a profile (.toml)",
        ));
    };
    let title = format!(
        "bagnold {} state of {}: {} particles, d = {} m, time {:e} s, strain {}",
        env!("CARGO_PKG_VERSION"),
        a.source,
        cell.sim().particles().len(),
        cell.spec().d_m,
        cell.sim().time(),
        cell.strain()
    );
    write_atomic(&a.lammps_data, lammps_data(&cell, &title)?.as_bytes())?;
    println!(
        "{}: {} particles -> {}",
        a.source,
        cell.sim().particles().len(),
        a.lammps_data.display()
    );
    Ok(())
}
