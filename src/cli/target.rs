//! `bagnold target PROFILE --void-ratio E`: find the shear velocity that gives e; and
//! `bagnold target --resume DIR`, the search whose checkpoint is in DIR, continued.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use bagnold::io::ResultSet;
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::checkpoint::{self, Checkpointer};
use bagnold::shear::observe::RunObserver;
use bagnold::shear::profile::Profile;
use bagnold::shear::run::{RunSettings, RunState};
use bagnold::shear::snapshot::{Series, Snapshots};
use bagnold::shear::target::{target_from, Search, TargetSettings, Trial, TrialState};
use bagnold::shear::threads::run_in;

use super::progress::{ProgressArgs, Reporter};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run profile (TOML); its shear velocity is the first trial.
    #[arg(required_unless_present = "resume")]
    profile: Option<PathBuf>,
    /// Target void ratio.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "resume"
    )]
    void_ratio: Option<f64>,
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
    #[arg(long, value_parser = super::thread_count)]
    threads: Option<usize>,
    /// Continue the search whose output folder is DIR from its checkpoint
    /// (DIR/checkpoint.bagnold), with the profile and the target stored in it; the result
    /// is that of a search never interrupted.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["profile", "out", "set", "void_ratio"])]
    resume: Option<PathBuf>,
    #[command(flatten)]
    progress: ProgressArgs,
}

/// The checkpoint's payload kind for a `bagnold target`.
const KIND: &str = "target";

/// What a search's checkpoint holds besides the cell and the trial's run state.
#[derive(serde::Serialize, serde::Deserialize)]
struct Fixed {
    name: String,
    /// The resolved profile, as `bagnold run` writes `profile.toml`.
    profile_toml: String,
    void_ratio: f64,
    tolerance: f64,
    max_trials: usize,
}

/// The context as written: the fixed part, the search so far, the trial's run rules and
/// the snapshot series.
type ContextRef<'a> = (&'a Fixed, &'a Search, &'a RunSettings, Option<&'a Series>);
/// The context as read back.
type Context = (Fixed, Search, RunSettings, Option<Series>);

/// Where a search starts: its fixed part, folder, cell, the search so far and the trial
/// under way, and the snapshot series so far (a resumed search's).
struct Start {
    fixed: Fixed,
    out: PathBuf,
    cell: ShearCell,
    search: Search,
    trial: Option<TrialState>,
    series: Option<Series>,
}

/// Snapshots written from the run's observer, their state read by the checkpoint hook:
/// behind a lock that the two take in turn.
struct Shots<'r, 'a>(&'r Mutex<Option<Snapshots<'a>>>);

impl RunObserver for Shots<'_, '_> {
    fn after_step(&mut self, cell: &ShearCell) -> bagnold::Result<()> {
        match self.0.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            Some(s) => s.after_step(cell),
            None => Ok(()),
        }
    }
}

pub fn run(a: Args) -> bagnold::Result<()> {
    let start = match &a.resume {
        Some(dir) => resumed(dir)?,
        None => fresh(&a)?,
    };
    let Start {
        fixed,
        out,
        mut cell,
        mut search,
        trial,
        series,
    } = start;
    let profile = bagnold::shear::profile::parse(&fixed.profile_toml, &[])?;
    let name = fixed.name.clone();
    let reporter = Reporter::new(&name, &a.progress, profile.output.progress)?;
    let mut results = ResultSet::open(&out)?;
    // Withdraw an old manifest and a killed writer's temporaries before the first
    // checkpoint lands in the folder.
    results.start()?;
    let t = TargetSettings {
        void_ratio: fixed.void_ratio,
        tolerance: fixed.tolerance,
        max_trials: fixed.max_trials,
        retrial: None,
    };
    super::warn_threads(a.threads);
    let particles = cell.sim().particles().len();
    let max_trials = fixed.max_trials;
    let mut done = search.trials.len();
    reporter.set_prefix(format!("{name} trial {}/{max_trials}", done + 1));
    // Snapshots (the profile's output.snapshots_every_*) run through every trial; a
    // resumed search goes on with the series its checkpoint holds.
    let snaps = Mutex::new(match (series, profile.snapshots()) {
        (Some(series), _) => Some(Snapshots::resume(&mut results, series)?),
        (None, Some(every)) => Some(Snapshots::start(&mut results, every, &cell)?),
        (None, None) => None,
    });
    let mut checkpoints = Checkpointer::new(
        out.join(checkpoint::FILE),
        KIND,
        (&profile.checkpoint).into(),
    );
    let watch = checkpoint::watch();
    let run = profile.run_settings();
    let found = run_in(a.threads, particles, || {
        let on_trial = |tr: &Trial| {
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
        let hook = |c: &ShearCell, s: &Search, ts: &RunSettings, st: &mut RunState| {
            let guard = snaps.lock().unwrap_or_else(|e| e.into_inner());
            let context: ContextRef = (&fixed, s, ts, guard.as_ref().map(Snapshots::state));
            checkpoints.after_step(&context, c, st)
        };
        let mut obs = (&reporter, Shots(&snaps));
        target_from(
            &mut cell,
            &run,
            &t,
            &mut search,
            trial,
            hook,
            on_trial,
            &mut obs,
        )
    });
    drop(watch);
    reporter.finish();
    let found = match found {
        // Resumed, the checkpoint would run into the same instability: it goes, so that
        // the folder does not block a new search.
        Err(e @ bagnold::Error::Unstable(_)) => {
            checkpoint::remove(checkpoints.path())?;
            return Err(e);
        }
        other => other?,
    };
    let snaps = snaps.into_inner().unwrap_or_else(|e| e.into_inner());
    let Some(r) = found else {
        // The series stops at its last due snapshot (the checkpoint's); no target.json,
        // no manifest: the folder is incomplete, to be continued.
        return Err(bagnold::Error::Interrupted(format!(
            "{}; checkpoint {} written, no target.json (incomplete); continue with `bagnold \
             target --resume {}`",
            super::place(),
            checkpoints.path().display(),
            out.display()
        )));
    };
    if let Some(snaps) = snaps {
        snaps.finish(&cell)?;
    }
    let json = serde_json::to_string_pretty(&r).map_err(|e| bagnold::Error::Io(e.to_string()))?;
    results.write("target.json", json.as_bytes())?;
    // The reported trial's profiles across the gap.
    results.write("profiles.csv", r.profiles.csv().as_bytes())?;
    results.finish()?;
    // A finished search needs no checkpoint (killed before this line, a resume finishes
    // again from it, to the same result).
    checkpoint::remove(checkpoints.path())?;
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

/// A new search: refused if its folder holds an unfinished search's checkpoint.
fn fresh(a: &Args) -> bagnold::Result<Start> {
    use bagnold::shear::profile::{folder_name, load};
    let path = a
        .profile
        .as_ref()
        .expect("clap requires PROFILE without --resume");
    let profile: Profile = load(path, &a.set)?;
    if a.max_trials == 0 {
        return Err(bagnold::Error::invalid("--max-trials", 0, ">= 1"));
    }
    let void_ratio = a
        .void_ratio
        .expect("clap requires --void-ratio without --resume");
    let name = profile.name.clone().unwrap_or_else(|| "run".into());
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-target", folder_name(&name))));
    let ckpt = out.join(checkpoint::FILE);
    if ckpt.exists() {
        return Err(bagnold::Error::Config(format!(
            "{} holds the checkpoint of an unfinished search ({}): continue it with `bagnold \
             target --resume {}`, or remove the file to start afresh",
            out.display(),
            ckpt.display(),
            out.display()
        )));
    }
    let cell = ShearCell::new(&profile.cell_spec())?;
    Ok(Start {
        fixed: Fixed {
            name,
            profile_toml: profile.to_toml_string(),
            void_ratio,
            tolerance: a.tolerance,
            max_trials: a.max_trials,
        },
        out,
        cell,
        search: Search::default(),
        trial: None,
        series: None,
    })
}

/// The search whose checkpoint is in `dir`, as it was when the checkpoint was written.
fn resumed(dir: &Path) -> bagnold::Result<Start> {
    let path = super::resume_checkpoint(dir, "search")?;
    let p: checkpoint::Payload<Context> = checkpoint::read_run(&path, KIND)?;
    let (fixed, search, settings, series) = p.context;
    Ok(Start {
        fixed,
        out: dir.to_path_buf(),
        cell: p.cell,
        search,
        trial: Some((settings, p.state)),
        series,
    })
}
