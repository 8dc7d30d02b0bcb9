//! A user's program: the seed cell from a profile, stepped to a strain, σn doubled midway,
//! the void ratio e and γ̇d read from the measurement sphere, and the columns borrowed.
//!
//! `cargo run --release --example embed` (a few seconds).

use std::path::Path;

use bagnold::{ShearCell, SpherePlacement};

fn main() -> bagnold::Result<()> {
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/seed-dense.toml");
    let mut cell = ShearCell::from_profile_path(&profile, &[])?;
    for (sigma_n_pa, strain) in [(950.0, 3.0), (1900.0, 3.0)] {
        cell.set_sigma_n(sigma_n_pa)?;
        cell.run_strain(strain)?;
        let s = cell.measure(&SpherePlacement::default())?;
        println!(
            "σn {sigma_n_pa:>6.0} Pa  strain {:.2}  e {:.3}  γ̇d {:.3} m/s  lid {:.0} Pa",
            cell.strain(),
            s.void_ratio,
            s.shear_rate_per_s * cell.spec().d_m,
            cell.lid_stress_pa(),
        );
    }
    // The columns, borrowed without a copy.
    let p = cell.sim().particles();
    let vx: &[f64] = p.velocities().x();
    let mean = vx.iter().sum::<f64>() / vx.len() as f64;
    println!("{} particles, mean vx {mean:.3} m/s", p.len());
    Ok(())
}
