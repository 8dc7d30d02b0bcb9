//! Result files, written atomically (a temporary file in the same folder, then a rename),
//! so a crash or a full disk never leaves a half-written result.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::measure::Sample;

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(d) = dir {
        std::fs::create_dir_all(d)
            .map_err(|e| Error::Io(format!("cannot create {}: {e}", d.display())))?;
    }
    let name = path
        .file_name()
        .ok_or_else(|| Error::Io(format!("{} is not a file path", path.display())))?;
    let tmp = path.with_file_name(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let io = |e: std::io::Error| Error::Io(format!("cannot write {}: {e}", path.display()));
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)
}

/// The time series of samples as CSV, one row per sample.
pub fn timeseries_csv(samples: &[Sample]) -> String {
    let mut s = String::from(
        "time_s,strain,lid_stress_pa,void_ratio,solid_fraction,shear_rate_per_s,sigma_n_pa,tau_pa,\
         sigma_zz_contact_pa,sigma_zz_kinetic_pa,sigma_xz_contact_pa,sigma_xz_kinetic_pa,\
         sigma_xx_pa,sigma_yy_pa,particles_in_sphere\n",
    );
    for x in samples {
        let (c, k) = (&x.stress_contact_pa, &x.stress_kinetic_pa);
        s.push_str(&format!(
            "{:.9e},{:.6},{:.6e},{:.6},{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{}\n",
            x.time_s,
            x.strain,
            x.lid_stress_pa,
            x.void_ratio,
            x.solid_fraction,
            x.shear_rate_per_s,
            x.sigma_n_pa,
            x.tau_pa,
            c[2][2],
            k[2][2],
            0.5 * (c[0][2] + c[2][0]),
            0.5 * (k[0][2] + k[2][0]),
            c[0][0] + k[0][0],
            c[1][1] + k[1][1],
            x.particles_in_sphere
        ));
    }
    s
}
