//! `bagnold run PROFILE`: one shear-cell run to a steady answer.

use std::path::PathBuf;

use bagnold::io::ResultSet;
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::checkpoint::{self, Checkpointer};
use bagnold::shear::observe::RunObserver;
use bagnold::shear::profile::Profile;
use bagnold::shear::run::{run_from, timeseries_csv, RunState};
use bagnold::shear::snapshot::{Series, Snapshots};
use bagnold::shear::threads::run_in;

use super::progress::{ProgressArgs, Reporter};

/// An energy closure beyond this (relative to the work in) is reported: the production
/// profiles close to a few 1e-3 (docs/validation.md).
const CLOSURE_WARN: f64 = 0.05;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run profile (TOML), e.g. profiles/table2-a.toml.
    #[arg(required_unless_present = "resume")]
    profile: Option<PathBuf>,
    /// Output folder (default: out/<profile name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a profile value, e.g. --set drive.sigma_n_pa=25000 (repeatable; a later
    /// --set of the same key wins).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: 1 below 25 000 particles, else every core). The whole
    /// run executes in a pool of this size.
    #[arg(long, value_parser = super::thread_count)]
    threads: Option<usize>,
    /// Continue the run whose output folder is DIR from its checkpoint (DIR/checkpoint.bagnold),
    /// with the profile stored in it; the results are those of a run never interrupted.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["profile", "out", "set"])]
    resume: Option<PathBuf>,
    #[command(flatten)]
    progress: ProgressArgs,
}

/// What a run's checkpoint holds besides the cell, the run's state and its snapshot series.
#[derive(serde::Serialize, serde::Deserialize)]
struct RunContext {
    name: String,
    /// The resolved profile, as `profile.toml` holds it.
    profile_toml: String,
}

/// The checkpoint's payload kind for a `bagnold run`.
const KIND: &str = "run";

pub fn run(a: Args) -> bagnold::Result<()> {
    let (profile, name, out, mut cell, mut state, series) = match &a.resume {
        Some(dir) => resumed(dir)?,
        None => fresh(&a)?,
    };
    let settings = profile.run_settings();
    let reporter = Reporter::new(&name, &a.progress, profile.output.progress)?;
    let mut results = ResultSet::open(&out)?;
    // Withdraw an old manifest and a killed writer's temporaries before the first
    // checkpoint lands in the folder.
    results.start()?;
    let context = RunContext {
        name: name.clone(),
        profile_toml: profile.to_toml_string(),
    };
    let mut checkpoints = Checkpointer::new(
        out.join(checkpoint::FILE),
        KIND,
        (&profile.checkpoint).into(),
    );
    super::warn_threads(a.threads);
    let particles = cell.sim().particles().len();
    super::at(format!(
        "{name}: strain {:.2} of at most {:.1}",
        cell.strain(),
        settings.max_strain
    ));
    // Snapshots: the first now, then as the run goes, the last at its end; a resumed run
    // goes on with the series its checkpoint holds.
    let mut snaps = match (series, profile.snapshots()) {
        (Some(series), _) => Some(Snapshots::resume(&mut results, series)?),
        (None, Some(every)) => Some(Snapshots::start(&mut results, every, &cell)?),
        (None, None) => None,
    };
    let watch = checkpoint::watch();
    let ran = run_in(a.threads, particles, || {
        run_from(
            &mut cell,
            &settings,
            &mut state,
            |c, s| {
                // The snapshot first: the checkpoint then holds the series with it.
                if let Some(snaps) = snaps.as_mut() {
                    snaps.after_step(c)?;
                }
                let series = snaps.as_ref().map(Snapshots::state);
                checkpoints.after_step(&(&context, series), c, s)
            },
            &mut &reporter,
        )
    });
    drop(watch);
    reporter.finish();
    let summary = match ran {
        // Resumed, the checkpoint would run into the same instability: it goes, so that
        // the folder does not block a new run (see `fresh`).
        Err(e @ bagnold::Error::Unstable(_)) => {
            checkpoint::remove(checkpoints.path())?;
            return Err(e);
        }
        other => other?,
    };
    let interrupted = summary.stop_reason == "interrupted";
    // An interrupted run's series stops at its last due snapshot (the checkpoint's); a
    // finished one ends with the final state.
    let snapshots = match snaps {
        Some(snaps) if interrupted => snaps.series().len(),
        Some(snaps) => {
            let n = snaps.series().len();
            snaps.finish(&cell)?;
            n
        }
        None => 0,
    };
    let samples = &state.samples;
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| bagnold::Error::Io(format!("summary: {e}")))?;
    results.write("summary.json", json.as_bytes())?;
    if profile.output.timeseries {
        results.write("timeseries.csv", timeseries_csv(samples).as_bytes())?;
    }
    let profiles = state.profiles(&cell, &settings);
    results.write("profiles.csv", profiles.csv().as_bytes())?;
    results.write("profile.toml", profile.to_toml_string().as_bytes())?;
    if interrupted {
        // The set stays without its manifest: incomplete, to be continued.
        let snapshots = match snapshots {
            0 => String::new(),
            n => format!(
                ", {n} snapshot{} (in {})",
                if n == 1 { "" } else { "s" },
                out.join(bagnold::shear::snapshot::COLLECTION).display()
            ),
        };
        return Err(bagnold::Error::Interrupted(format!(
            "{}; checkpoint {}, the partial summary{snapshots} written, no manifest.json \
             (incomplete); continue with `bagnold run --resume {}`",
            super::place(),
            checkpoints.path().display(),
            out.display()
        )));
    }
    results.finish()?;
    // A finished run needs no checkpoint (killed before this line, a resume finishes
    // again from it, to the same results).
    checkpoint::remove(checkpoints.path())?;
    println!(
        "{name}: e = {:.4} ± {:.4}, γ̇ = {:.4} ± {:.4} /s, γ̇d = {:.4} m/s, σn = {:.1} ± {:.1} Pa \
         (lid {:.1}, target {:.1}), I = {:.3}, {} at strain {:.1}, energy closure {}, \
         {:.1} s, {:.3e} particle-steps/s, model: {} -> {}",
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
        summary
            .energy_closure_rel
            .map_or("undefined".into(), |c| format!("{c:.2e}")),
        summary.wall_s,
        summary.particle_steps_per_s,
        summary.ingredients.join(" "),
        out.display()
    );
    // Over a steady window only: a window of a few samples has next to no work in, and
    // its closure relative to that work says nothing.
    let closure = summary.energy_closure_rel.unwrap_or(0.0);
    if summary.steady && closure.abs() > CLOSURE_WARN {
        eprintln!(
            "bagnold: warning: the energy ledger closes only to {closure:.2e} of the work in \
             over the steady window (more than {CLOSURE_WARN:e}): the time step is too coarse \
             for these contacts; raise time.steps_per_contact"
        );
    }
    for w in &summary.validity.warnings {
        eprintln!("bagnold: warning: not a measurement: {w}");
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

/// What a run starts from: its profile, name, folder, cell and state, and the snapshot
/// series so far (a resumed run's).
type Start = (
    Profile,
    String,
    PathBuf,
    ShearCell,
    RunState,
    Option<Series>,
);

/// A new run of the profile: refused if its folder holds an unfinished run's checkpoint.
fn fresh(a: &Args) -> bagnold::Result<Start> {
    let path = a
        .profile
        .as_ref()
        .expect("clap requires PROFILE without --resume");
    let profile = bagnold::shear::profile::load(path, &a.set)?;
    let name = profile.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into())
    });
    let folder = bagnold::shear::profile::folder_name(&name);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(folder));
    let ckpt = out.join(checkpoint::FILE);
    if ckpt.exists() {
        return Err(bagnold::Error::Config(format!(
            "{} holds the checkpoint of an unfinished run ({}): continue it with `bagnold run \
             --resume {}`, or remove the file to start afresh",
            out.display(),
            ckpt.display(),
            out.display()
        )));
    }
    let cell = ShearCell::new(&profile.cell_spec())?;
    let state = RunState::new(&cell, &profile.run_settings());
    Ok((profile, name, out, cell, state, None))
}

/// The run whose checkpoint is in `dir`, as it was when the checkpoint was written.
fn resumed(dir: &std::path::Path) -> bagnold::Result<Start> {
    let path = super::resume_checkpoint(dir, "run")?;
    let p: checkpoint::Payload<(RunContext, Option<Series>)> = checkpoint::read_run(&path, KIND)?;
    let (context, series) = p.context;
    let profile = bagnold::shear::profile::parse(&context.profile_toml, &[])?;
    Ok((
        profile,
        context.name,
        dir.to_path_buf(),
        p.cell,
        p.state,
        series,
    ))
}
