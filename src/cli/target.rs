//! `bagnold target PROFILE --void-ratio E`: find the shear velocity that gives e.

use std::path::PathBuf;

use bagnold::io::ResultSet;
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::snapshot::Snapshots;
use bagnold::shear::target::{target_observed, TargetSettings};
use bagnold::shear::threads::run_in;

use super::progress::{ProgressArgs, Reporter};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run profile (TOML); its shear velocity is the first trial.
    profile: PathBuf,
    /// Target void ratio.
    #[arg(long, allow_negative_numbers = true)]
    void_ratio: f64,
    /// Accept |e − target| up to this.
    #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
    tolerance: f64,
    /// Give up after this many trials.
    #[arg(long, default_value_t = 8)]
    max_trials: usize,
    /// Output folder for target.json (default: out/<profile name>-target).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a profile value (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: 1 below 25 000 particles, else every core). The whole
    /// run executes in a pool of this size.
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    progress: ProgressArgs,
}

pub fn run(a: Args) -> bagnold::Result<()> {
    use bagnold::shear::profile::{folder_name, load};
    let profile = load(&a.profile, &a.set)?;
    if a.max_trials == 0 {
        return Err(bagnold::Error::invalid("--max-trials", 0, ">= 1"));
    }
    let name = profile.name.clone().unwrap_or_else(|| "run".into());
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-target", folder_name(&name))));
    let reporter = Reporter::new(&name, &a.progress, profile.output.progress)?;
    let mut results = ResultSet::open(&out)?;
    let mut cell = ShearCell::new(&profile.cell_spec())?;
    let t = TargetSettings {
        void_ratio: a.void_ratio,
        tolerance: a.tolerance,
        max_trials: a.max_trials,
        retrial: None,
    };
    super::warn_threads(a.threads);
    let particles = cell.sim().particles().len();
    let max_trials = a.max_trials;
    reporter.set_prefix(format!("{name} trial 1/{max_trials}"));
    let mut done = 0;
    // Snapshots (the profile's output.snapshots_every_*) run through every trial.
    let mut snaps = match profile.snapshots() {
        Some(every) => Some(Snapshots::start(&mut results, every, &cell)?),
        None => None,
    };
    let r = run_in(a.threads, particles, || {
        let on_trial = |tr: &bagnold::shear::target::Trial| {
            done += 1;
            super::at(format!(
                "{name}: after the trial at V = {:.4} m/s (e = {:.4})",
                tr.shear_velocity_m_per_s, tr.void_ratio
            ));
            reporter.println(&format!(
                "trial V = {:.4} m/s: e = {:.4} ± {:.4}, γ̇d = {:.4} m/s{}",
                tr.shear_velocity_m_per_s,
                tr.void_ratio,
                tr.void_ratio_stderr,
                tr.gamma_dot_d_m_per_s,
                if tr.steady { "" } else { " (not steady)" }
            ));
            reporter.set_prefix(format!("{name} trial {}/{max_trials}", done + 1));
        };
        let run = profile.run_settings();
        match snaps.as_mut() {
            Some(snaps) => target_observed(&mut cell, &run, &t, on_trial, &mut (&reporter, snaps)),
            None => target_observed(&mut cell, &run, &t, on_trial, &mut &reporter),
        }
    })?;
    reporter.finish();
    if let Some(snaps) = snaps {
        snaps.finish(&cell)?;
    }
    let json = serde_json::to_string_pretty(&r).map_err(|e| bagnold::Error::Io(e.to_string()))?;
    results.write("target.json", json.as_bytes())?;
    // The reported trial's profiles across the gap.
    results.write("profiles.csv", r.profiles.csv().as_bytes())?;
    results.finish()?;
    println!(
        "{}: V = {:.4} m/s gives e = {:.4} (target {} ± {}) after {} trials -> {}",
        if r.converged {
            "converged"
        } else {
            "not converged"
        },
        r.shear_velocity_m_per_s,
        r.summary.void_ratio,
        r.target_void_ratio,
        r.tolerance,
        r.trials.len(),
        out.display()
    );
    if !r.converged {
        return Err(bagnold::Error::NotConverged(format!(
            "no trial within ±{} of e = {} in {} trials; the closest is in {}",
            r.tolerance,
            r.target_void_ratio,
            r.trials.len(),
            out.join("target.json").display()
        )));
    }
    Ok(())
}
