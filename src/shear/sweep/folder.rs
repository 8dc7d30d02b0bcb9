//! A sweep's output folder: `sweep-plan.json` (the sweep it holds), and one folder per
//! point, `point-K/`, holding that point's result set.
//!
//! - **The plan** is written by every `bagnold sweep` that runs points (atomically, the
//!   same bytes from every Slurm task), and checked first: a folder holding another
//!   sweep's points (other keys, values or base profile) is refused, so results of two
//!   sweeps never mix. `collect` reads the points to expect from it.
//! - **A finished point** is a complete result set (`manifest.json` written last, see
//!   [`crate::io::ResultSet`]): the files `bagnold run` writes (`summary.json`,
//!   `timeseries.csv` unless switched off, `profiles.csv`, `profile.toml`) and `point.json` (the point's
//!   number and values). A finished point is never run again.
//! - **A failed point** leaves `error.json` (its error and exit code) and no manifest; a
//!   later attempt removes it first.
//! - **A point under way** holds its checkpoint, `checkpoint.bagnold` (payload kind
//!   `sweep-point`, written as the profile's `[checkpoint]` says and on SIGINT/SIGTERM,
//!   [`crate::shear::checkpoint`]); a point stopped by a signal also holds its partial
//!   `summary.json` (`"stop_reason": "interrupted"`), `timeseries.csv` and `profile.toml`,
//!   but no manifest. The next attempt continues from the checkpoint, to the bytes of a
//!   point never interrupted (`tests/sweep.rs`), and removes it once the set is complete.
//! - **A missing point** has neither manifest nor error: never started, or killed while
//!   running (then with its checkpoint, if one was due).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::{Point, Sweep};
use crate::error::{Error, Result};
use crate::io::{write_atomic, ResultSet, MANIFEST};
use crate::measure::Sample;
use crate::scene::shear_cell::ShearCell;
use crate::shear::checkpoint::{self, Checkpointer, Payload};
use crate::shear::observe::{Progress, RunObserver};
use crate::shear::run::{run_from, timeseries_csv, RunState, Summary};
use crate::shear::threads::run_in;

/// The sweep a folder holds.
pub const PLAN_FILE: &str = "sweep-plan.json";
/// A point's number and values, in its result set.
pub const POINT_FILE: &str = "point.json";
/// A failed point's error, in its folder.
pub const ERROR_FILE: &str = "error.json";
/// Written in a plan, so a later format can tell its own from this one.
const FORMAT: &str = "bagnold-sweep/1";
/// The payload kind of a point's checkpoint.
const CHECKPOINT_KIND: &str = "sweep-point";

/// The folder of point `k` in the sweep folder `dir`: `dir/point-k`.
pub fn point_dir(dir: &Path, k: usize) -> PathBuf {
    dir.join(format!("point-{k}"))
}

/// `sweep-plan.json`: what a sweep folder holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Plan {
    pub format: String,
    /// The profile's path as given (for the reader; not compared).
    pub profile: String,
    pub keys: Vec<String>,
    /// The profile without `[sweep]`, canonical TOML.
    pub base_profile: String,
    pub points: Vec<PlanPoint>,
}

/// One point of a plan, as in `point.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanPoint {
    pub point: usize,
    /// The `--set` overrides that make the point's profile (compared as text: exact).
    pub overrides: Vec<String>,
    pub values: serde_json::Map<String, serde_json::Value>,
}

impl PlanPoint {
    fn of(p: &Point) -> Self {
        Self {
            point: p.index,
            overrides: p.overrides.clone(),
            values: p.values.clone(),
        }
    }

    /// The same point: number and overrides (the values are their JSON reading).
    fn same(&self, other: &PlanPoint) -> bool {
        self.point == other.point && self.overrides == other.overrides
    }
}

impl Plan {
    /// The plan of `sweep`, read from the profile at `profile`.
    pub fn of(sweep: &Sweep, profile: &Path) -> Self {
        Self {
            format: FORMAT.to_string(),
            profile: profile.display().to_string(),
            keys: sweep.keys.clone(),
            base_profile: sweep.base.clone(),
            points: sweep.points.iter().map(PlanPoint::of).collect(),
        }
    }

    /// The same sweep: keys, base profile and every point's overrides.
    fn same(&self, other: &Plan) -> bool {
        self.keys == other.keys
            && self.base_profile == other.base_profile
            && self.points.len() == other.points.len()
            && self
                .points
                .iter()
                .zip(&other.points)
                .all(|(a, b)| a.same(b))
    }

    /// The plan in the sweep folder `dir`.
    pub fn read(dir: &Path) -> Result<Plan> {
        let path = dir.join(PLAN_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                Error::Config(format!(
                    "{} is not a sweep folder: it has no {PLAN_FILE} (`bagnold sweep PROFILE \
                     --out DIR` or `--point K --out DIR` writes it)",
                    dir.display()
                ))
            } else {
                Error::Io(format!("cannot read {}: {e}", path.display()))
            }
        })?;
        let plan: Plan = serde_json::from_str(&text)
            .map_err(|e| Error::Config(format!("{} is not a sweep plan: {e}", path.display())))?;
        if plan.format != FORMAT {
            return Err(Error::Config(format!(
                "{}: format `{}`, this bagnold reads `{FORMAT}`",
                path.display(),
                plan.format
            )));
        }
        if plan.points.iter().enumerate().any(|(k, p)| p.point != k) {
            return Err(Error::Config(format!(
                "{}: points are not numbered 0, 1, 2, ... in order",
                path.display()
            )));
        }
        Ok(plan)
    }

    /// Write this plan into `dir`, or check that the one there is the same sweep. Run
    /// before any point: it also proves `dir` writable.
    pub fn settle(&self, dir: &Path) -> Result<()> {
        if dir.join(PLAN_FILE).exists() {
            let there = Plan::read(dir)?;
            if !there.same(self) {
                return Err(Error::Config(format!(
                    "{} holds another sweep's points (its {PLAN_FILE}, from {}, differs from \
                     {}'s in its keys, values or base profile); use another --out, or remove \
                     the folder",
                    dir.display(),
                    there.profile,
                    self.profile
                )));
            }
            return Ok(());
        }
        write_atomic(&dir.join(PLAN_FILE), pretty(self)?.as_bytes())
    }
}

/// A failed point's record (`error.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ErrorRecord {
    pub point: usize,
    pub overrides: Vec<String>,
    /// The error as the command line prints it.
    pub error: String,
    /// The exit code of the error's class (`bagnold::error::exit`).
    pub exit_code: i32,
}

/// What a point's folder holds.
#[derive(Debug)]
pub enum PointState {
    /// A complete result set of this point; its `summary.json` as JSON.
    Finished(serde_json::Value),
    /// The point failed; its error.
    Failed(ErrorRecord),
    /// Never started (`started` false), or started and not finished: running, or killed.
    Missing { started: bool },
}

/// The state of point `p` of the plan in `dir`. A folder whose files contradict the plan
/// (another point's `point.json`, an unreadable summary) is reported as failed, with why.
pub fn state(dir: &Path, p: &PlanPoint) -> PointState {
    let here = point_dir(dir, p.point);
    let failed = |error: String| {
        PointState::Failed(ErrorRecord {
            point: p.point,
            overrides: p.overrides.clone(),
            error,
            exit_code: crate::error::exit::IO,
        })
    };
    let read = |name: &str| std::fs::read_to_string(here.join(name));
    if here.join(MANIFEST).is_file() {
        let point: PlanPoint = match read(POINT_FILE).map(|t| serde_json::from_str(&t)) {
            Ok(Ok(point)) => point,
            Ok(Err(e)) => return failed(format!("{}: {e}", here.join(POINT_FILE).display())),
            Err(e) => return failed(format!("{}: {e}", here.join(POINT_FILE).display())),
        };
        if !point.same(p) {
            return failed(format!(
                "{} holds point {} ({}), not this plan's point {} ({})",
                here.display(),
                point.point,
                point.overrides.join(" "),
                p.point,
                p.overrides.join(" ")
            ));
        }
        return match read("summary.json").map(|t| serde_json::from_str(&t)) {
            Ok(Ok(summary)) => PointState::Finished(summary),
            Ok(Err(e)) => failed(format!("{}: {e}", here.join("summary.json").display())),
            Err(e) => failed(format!("{}: {e}", here.join("summary.json").display())),
        };
    }
    match read(ERROR_FILE).map(|t| serde_json::from_str::<ErrorRecord>(&t)) {
        Ok(Ok(record)) => PointState::Failed(record),
        Ok(Err(e)) => failed(format!("{}: {e}", here.join(ERROR_FILE).display())),
        Err(_) => PointState::Missing {
            started: here.is_dir(),
        },
    }
}

/// What running a point came to.
#[derive(Debug)]
pub enum Outcome {
    /// Run now; its summary (written, with `stop_reason` "converged" or "max_strain").
    Ran(Box<Summary>),
    /// Already finished in the folder: not run again.
    Complete,
    /// Stopped by SIGINT or SIGTERM at this strain: its checkpoint and partial summary
    /// written, no manifest; the next attempt continues from the checkpoint.
    Interrupted {
        /// The nominal strain the point stopped at.
        strain: f64,
    },
    /// Not started: a stop was asked for before its turn.
    NotStarted,
}

/// What a point's checkpoint holds besides the cell and the run's state: the point (its
/// number and overrides; not its JSON values, which postcard cannot read back) and its
/// profile, so that a checkpoint is continued only by the point that wrote it.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct PointContext {
    point: usize,
    overrides: Vec<String>,
    /// The point's resolved profile, as its `profile.toml` holds it.
    profile_toml: String,
}

/// Run point `k` of `sweep` into `dir/point-k` on `threads` threads (default: as
/// `bagnold run` chooses), unless it is finished there already; a point with a
/// checkpoint continues from it. `plan` must have been [settled](Plan::settle) in `dir`.
/// On failure the error is also recorded in the point's `error.json` (not on a stop by a
/// signal, which is [`Outcome::Interrupted`]). `obs` sees the run (progress, samples).
pub fn run_point(
    plan: &Plan,
    sweep: &Sweep,
    k: usize,
    dir: &Path,
    threads: Option<usize>,
    obs: &mut (dyn RunObserver + Send),
) -> Result<Outcome> {
    let p = &sweep.points[k];
    if let PointState::Finished(_) = state(dir, &plan.points[k]) {
        return Ok(Outcome::Complete);
    }
    let here = point_dir(dir, k);
    match std::fs::remove_file(here.join(ERROR_FILE)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(Error::Io(format!(
                "cannot remove {}: {e}",
                here.join(ERROR_FILE).display()
            )))
        }
        _ => {}
    }
    let result = run_into(p, &here, threads, obs);
    if let Err(e) = &result {
        let record = ErrorRecord {
            point: k,
            overrides: p.overrides.clone(),
            error: e.to_string(),
            exit_code: e.exit_code(),
        };
        let written =
            pretty(&record).and_then(|j| write_atomic(&here.join(ERROR_FILE), j.as_bytes()));
        if let Err(w) = written {
            return Err(Error::Io(format!(
                "{e}; and its {ERROR_FILE} could not be written: {w}"
            )));
        }
    }
    result
}

/// The run itself: the same result set `bagnold run` writes, and `point.json`; from the
/// point's checkpoint if it has one.
fn run_into(
    p: &Point,
    here: &Path,
    threads: Option<usize>,
    obs: &mut (dyn RunObserver + Send),
) -> Result<Outcome> {
    let mut results = ResultSet::open(here)?;
    // Withdraw an old manifest and a killed writer's temporaries before the first
    // checkpoint lands in the folder.
    results.start()?;
    let settings = p.profile.run_settings();
    let context = PointContext {
        point: p.index,
        overrides: p.overrides.clone(),
        profile_toml: p.profile.to_toml_string(),
    };
    let path = here.join(checkpoint::FILE);
    // A checkpoint of another point or profile (copied in by hand) is not continued: the
    // point starts afresh and its first checkpoint replaces the file.
    let resumed = match path.exists() {
        true => {
            let saved: Payload<PointContext> = checkpoint::read_run(&path, CHECKPOINT_KIND)?;
            (saved.context == context).then_some((saved.cell, saved.state))
        }
        false => None,
    };
    let (mut cell, mut state) = match resumed {
        Some(saved) => saved,
        None => {
            let cell = ShearCell::new(&p.profile.cell_spec())?;
            let state = RunState::new(&cell, &settings);
            (cell, state)
        }
    };
    let mut checkpoints = Checkpointer::new(
        path.clone(),
        CHECKPOINT_KIND,
        (&p.profile.checkpoint).into(),
    );
    // The profile's count is the cell's, platforms included.
    let particles = p.profile.cell.particles;
    let ran = run_in(threads, particles, || {
        run_from(
            &mut cell,
            &settings,
            &mut state,
            |c, s| checkpoints.after_step(&context, c, s),
            obs,
        )
    });
    let summary = match ran {
        // Continued, the checkpoint would run into the same instability: it goes.
        Err(e @ Error::Unstable(_)) => {
            checkpoint::remove(&path)?;
            return Err(e);
        }
        other => other?,
    };
    results.write("summary.json", pretty(&summary)?.as_bytes())?;
    if p.profile.output.timeseries {
        results.write("timeseries.csv", timeseries_csv(&state.samples).as_bytes())?;
    }
    let settings = p.profile.run_settings();
    results.write(
        "profiles.csv",
        state.profiles(&cell, &settings).csv().as_bytes(),
    )?;
    results.write("profile.toml", p.profile.to_toml_string().as_bytes())?;
    if summary.stop_reason == "interrupted" {
        // The set stays without its manifest: incomplete, to be continued.
        return Ok(Outcome::Interrupted {
            strain: summary.strain,
        });
    }
    results.write(POINT_FILE, pretty(&PlanPoint::of(p))?.as_bytes())?;
    results.finish()?;
    // A finished point needs no checkpoint (killed before this line, the point is
    // complete: its manifest is written).
    checkpoint::remove(&path)?;
    Ok(Outcome::Ran(Box::new(summary)))
}

/// Tells a closure the progress of one point (for [`run_all`]).
struct PointProgress<'a, F> {
    point: &'a Point,
    on_progress: &'a F,
}

impl<F: Fn(&Point, &Progress)> RunObserver for PointProgress<'_, F> {
    fn progress(&mut self, p: &Progress) {
        (self.on_progress)(self.point, p)
    }
    fn sample(&mut self, _: &Sample, p: &Progress) {
        (self.on_progress)(self.point, p)
    }
}

fn pretty<T: Serialize>(v: &T) -> Result<String> {
    serde_json::to_string_pretty(v).map_err(|e| Error::Io(format!("json: {e}")))
}

/// Run every point of `sweep` not yet finished in `dir`, `jobs` at a time, each on one
/// thread (the points are independent; a 912-particle cell runs fastest on one thread).
/// `on_progress` sees each running point's progress, `on_done` each point as it ends
/// (both from the thread that runs it). Returns each point's outcome, in point order; one
/// point's failure does not stop the others. Once a stop is asked for
/// ([`checkpoint::request_stop`]) the running points checkpoint and stop, and the points
/// not yet started are [`Outcome::NotStarted`].
pub fn run_all(
    plan: &Plan,
    sweep: &Sweep,
    dir: &Path,
    jobs: usize,
    on_progress: impl Fn(&Point, &Progress) + Sync,
    on_done: impl Fn(&Point, &Result<Outcome>) + Sync,
) -> Vec<Result<Outcome>> {
    // Plain threads taking the next point, not a rayon pool: each point installs its own
    // one-thread pool (`threads::run_in`), and a rayon worker waiting on another pool's
    // `install` steals more points meanwhile, running more than `jobs` at once.
    let n = sweep.points.len();
    let next = AtomicUsize::new(0);
    let outcomes: Mutex<Vec<Option<Result<Outcome>>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, n.max(1)) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= n {
                    break;
                }
                let point = &sweep.points[k];
                let r = match checkpoint::stop_requested() {
                    true => Ok(Outcome::NotStarted),
                    false => {
                        let mut obs = PointProgress {
                            point,
                            on_progress: &on_progress,
                        };
                        run_point(plan, sweep, k, dir, Some(1), &mut obs)
                    }
                };
                on_done(point, &r);
                outcomes.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(r);
            });
        }
    });
    outcomes
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|r| r.expect("every point is taken by one worker"))
        .collect()
}
