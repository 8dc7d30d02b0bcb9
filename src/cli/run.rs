//! `bagnold run PROFILE`: one shear-cell run to a steady answer.

use std::path::PathBuf;

use bagnold::io::ResultSet;
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::run::{run_to_steady, timeseries_csv};
use bagnold::shear::threads::run_in;
use indicatif::{ProgressBar, ProgressStyle};

/// An energy closure beyond this (relative to the work in) is reported: the production
/// profiles close to a few 1e-3 (docs/validation.md).
const CLOSURE_WARN: f64 = 0.05;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run profile (TOML), e.g. profiles/table2-a.toml.
    profile: PathBuf,
    /// Output folder (default: out/<profile name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a profile value, e.g. --set drive.sigma_n_pa=25000 (repeatable; a later
    /// --set of the same key wins).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: 1 below 25 000 particles, else every core). The whole
    /// run executes in a pool of this size.
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(a: Args) -> bagnold::Result<()> {
    let profile = bagnold::shear::profile::load(&a.profile, &a.set)?;
    let name = profile.name.clone().unwrap_or_else(|| {
        a.profile
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into())
    });
    let folder = bagnold::shear::profile::folder_name(&name);
    let out = a.out.unwrap_or_else(|| PathBuf::from("out").join(folder));
    let settings = profile.run_settings();
    let mut results = ResultSet::open(&out)?;
    let mut cell = ShearCell::new(&profile.cell_spec())?;
    let bar = if profile.output.progress {
        ProgressBar::new(1000)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {percent:>3}% eta {eta} {msg}")
            .expect("static template")
            .progress_chars("=> "),
    );
    bar.set_prefix(name.clone());
    super::warn_threads(a.threads);
    let particles = cell.sim().particles().len();
    super::at(format!(
        "{name}: strain 0 of at most {:.1}",
        settings.max_strain
    ));
    let (summary, samples) = run_in(a.threads, particles, || {
        run_to_steady(&mut cell, &settings, |s, p| {
            super::at(format!(
                "{name}: strain {:.2} of at most {:.1} ({})",
                s.strain,
                p.max_strain,
                if p.steady { "steady" } else { "transient" }
            ));
            bar.set_position((1000.0 * p.strain / p.max_strain).min(1000.0) as u64);
            bar.set_message(format!(
                "strain {:.2} {} e {:.3} γ̇ {:.3}/s  rel.err γ̇ {:.1e} e {:.1e}",
                s.strain,
                if p.steady { "steady" } else { "transient" },
                p.void_ratio,
                p.shear_rate_per_s,
                p.rel_err_shear_rate,
                p.rel_err_void_ratio
            ));
        })
    })?;
    bar.finish_and_clear();
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| bagnold::Error::Io(format!("summary: {e}")))?;
    results.write("summary.json", json.as_bytes())?;
    if profile.output.timeseries {
        results.write("timeseries.csv", timeseries_csv(&samples).as_bytes())?;
    }
    results.write("profile.toml", profile.to_toml_string().as_bytes())?;
    results.finish()?;
    println!(
        "{name}: e = {:.4} ± {:.4}, γ̇ = {:.4} ± {:.4} /s, γ̇d = {:.4} m/s, σn = {:.1} ± {:.1} Pa \
         (lid {:.1}, target {:.1}), I = {:.3}, {} at strain {:.1}, energy closure {:.2e}, \
         {:.1} s, {:.3e} particle-steps/s -> {}",
        summary.void_ratio,
        summary.void_ratio_stderr,
        summary.shear_rate_per_s,
        summary.shear_rate_per_s_stderr,
        summary.gamma_dot_d_m_per_s,
        summary.sigma_n_pa,
        summary.sigma_n_pa_stderr,
        summary.lid_stress_pa,
        summary.sigma_n_target_pa,
        summary.inertial_number,
        summary.stop_reason,
        summary.strain,
        summary.energy_closure_rel,
        summary.wall_s,
        summary.particle_steps_per_s,
        out.display()
    );
    // Over a steady window only: a window of a few samples has next to no work in, and
    // its closure relative to that work says nothing.
    if summary.steady && summary.energy_closure_rel.abs() > CLOSURE_WARN {
        eprintln!(
            "bagnold: warning: the energy ledger closes only to {:.2e} of the work in over the \
             steady window (more than {CLOSURE_WARN:e}): the time step is too coarse for these \
             contacts; raise time.steps_per_contact",
            summary.energy_closure_rel
        );
    }
    if summary.stop_reason != "converged" {
        return Err(bagnold::Error::NotConverged(format!(
            "{name}: the stopping rule (steady, errors of γ̇ and e under tolerance) was not met \
             by measure.max_strain = {:.1}{}; results written to {}",
            summary.strain,
            if summary.steady {
                ""
            } else {
                ", and the window is not steady"
            },
            out.display()
        )));
    }
    Ok(())
}
