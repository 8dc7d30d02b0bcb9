//! Running a plan: each root on the rayon pool, each point's children in parallel once it
//! is done, a failed point reported with its error and its children skipped. With a
//! checkpoint [`Store`], a point already complete is taken from it and a point under way
//! continues from its checkpoint ([`super::resume`]).

use std::time::Instant;

use rayon::prelude::*;

use super::resume::{self, Store};
use super::{Failure, Outcome, Point, PointResult, Start, Velocity};
use crate::error::{Error, Result};
use crate::measure::Sample;
use crate::scene::shear_cell::ShearCell;
use crate::shear::checkpoint::{stop_requested, Checkpointer};
use crate::shear::observe::{Progress, RunObserver};
use crate::shear::profile;
use crate::shear::run::{run_from, Control, RunSettings, RunState};
use crate::shear::target::{target_from, Search, TargetSettings};

/// A point's progress as it runs: its id and where its run is (from any worker thread).
pub type OnProgress<'a> = &'a (dyn Fn(&str, &Progress) + Sync);

/// Hands one point's progress on with its id.
struct PointProgress<'a> {
    id: &'a str,
    on_progress: OnProgress<'a>,
}

impl RunObserver for PointProgress<'_> {
    fn progress(&mut self, p: &Progress) {
        (self.on_progress)(self.id, p)
    }
    fn sample(&mut self, _: &Sample, p: &Progress) {
        (self.on_progress)(self.id, p)
    }
}

/// Built-in starting profiles (the files of `profiles/`, compiled in; the paper's plan and
/// the loose rows' variants both start from them).
pub(super) fn builtin(name: &str) -> Result<&'static str> {
    Ok(match name {
        "table2-a" => include_str!("../../profiles/table2-a.toml"),
        "table2-b" => include_str!("../../profiles/table2-b.toml"),
        "table2-c" => include_str!("../../profiles/table2-c.toml"),
        "table2-e" => include_str!("../../profiles/table2-e.toml"),
        "table2-f" => include_str!("../../profiles/table2-f.toml"),
        "table2-g" => include_str!("../../profiles/table2-g.toml"),
        "table3-a" => include_str!("../../profiles/table3-a.toml"),
        "table3-b" => include_str!("../../profiles/table3-b.toml"),
        "table3-c" => include_str!("../../profiles/table3-c.toml"),
        other => {
            return Err(Error::invalid(
                "paper profile",
                other,
                "one of table2-a..c, table2-e..g, table3-a..c",
            ))
        }
    })
}

fn ids(points: &[Point], out: &mut Vec<String>) {
    for p in points {
        out.push(p.id.clone());
        ids(&p.children, out);
    }
}

/// Run the plan. `on_done` sees each point as it finishes (from any worker thread). A
/// point that fails (an unstable run, say) is reported with its error, its children are
/// skipped, and the rest of the plan goes on.
pub fn execute(points: &[Point], on_done: &(dyn Fn(&PointResult) + Sync)) -> Outcome {
    execute_with(points, None, on_done, &|_, _| {})
}

/// [`execute`], with `on_progress` told where each running point is every
/// [`crate::shear::observe::PROGRESS_EVERY_STEPS`] steps and at each sample.
pub fn execute_observed(
    points: &[Point],
    on_done: &(dyn Fn(&PointResult) + Sync),
    on_progress: OnProgress,
) -> Outcome {
    execute_with(points, None, on_done, on_progress)
}

/// [`execute`], with checkpoints in `store` when given: a point complete there is not run
/// again (`on_done` sees it all the same), a point under way continues from its
/// checkpoint, each running point writes one as the store's policy says and on a stop
/// ([`crate::shear::checkpoint::request_stop`]), after which points not yet started fail
/// as interrupted; `on_progress` as in [`execute_observed`] (a resumed point's progress
/// goes on from its checkpoint's).
pub fn execute_with(
    points: &[Point],
    store: Option<&Store>,
    on_done: &(dyn Fn(&PointResult) + Sync),
    on_progress: OnProgress,
) -> Outcome {
    let parts: Vec<Outcome> = points
        .par_iter()
        .map(|p| execute_point(p, None, "", store, on_done, on_progress))
        .collect();
    let mut out = Outcome::default();
    for o in parts {
        out.results.extend(o.results);
        out.failures.extend(o.failures);
    }
    out
}

fn execute_point(
    p: &Point,
    parent: Option<(&ShearCell, &PointResult)>,
    parent_key: &str,
    store: Option<&Store>,
    on_done: &(dyn Fn(&PointResult) + Sync),
    on_progress: OnProgress,
) -> Outcome {
    let key = resume::key(p, parent_key);
    match finish_point(p, parent, &key, store, on_progress) {
        Ok((cell, result)) => {
            on_done(&result);
            let kids: Vec<Outcome> = p
                .children
                .par_iter()
                .map(|c| {
                    execute_point(c, Some((&cell, &result)), &key, store, on_done, on_progress)
                })
                .collect();
            let mut out = Outcome {
                results: vec![result],
                failures: vec![],
            };
            for k in kids {
                out.results.extend(k.results);
                out.failures.extend(k.failures);
            }
            out
        }
        Err(e) => {
            let mut skipped = Vec::new();
            ids(&p.children, &mut skipped);
            Outcome {
                results: vec![],
                failures: vec![Failure {
                    id: p.id.clone(),
                    message: e.to_string(),
                    skipped,
                }],
            }
        }
    }
}

/// The point's final cell and result: from the store if it is complete there, else run
/// (from its checkpoint if it has one) and recorded complete.
fn finish_point(
    p: &Point,
    parent: Option<(&ShearCell, &PointResult)>,
    key: &str,
    store: Option<&Store>,
    on_progress: OnProgress,
) -> Result<(ShearCell, PointResult)> {
    if let Some(s) = store {
        if let Some((result, cell)) = s.load_done(&p.id, key)? {
            return Ok((cell, result));
        }
    }
    if store.map_or(stop_requested(), Store::stopped) {
        return Err(Error::Interrupted(format!("{}: not started", p.id)));
    }
    let (cell, result) = run_point(p, parent, key, store, on_progress)?;
    if let Some(s) = store {
        s.write_done(&p.id, key, &result, &cell)?;
    }
    Ok((cell, result))
}

/// Where a point starts: a fresh packing, or its parent's final state changed as the point
/// says; and how, in words.
fn start_cell(
    p: &Point,
    parent: Option<(&ShearCell, &PointResult)>,
) -> Result<(ShearCell, String)> {
    Ok(match (&p.start, parent) {
        (Start::Fresh { profile, overrides }, _) => {
            let prof = profile::parse(builtin(profile)?, overrides)?;
            let over = if overrides.is_empty() {
                String::new()
            } else {
                format!(" with {}", overrides.join(", "))
            };
            (
                ShearCell::new(&super::plan::point_spec(&prof))?,
                format!("fresh packing (profiles/{profile}.toml{over})"),
            )
        }
        (Start::Continue, Some((c, r))) => {
            let mut c = match p.d_m {
                Some(d) if d != c.spec.d_m => c.rescaled(d)?,
                _ => c.clone(),
            };
            let sigma_old = c.target_sigma_pa;
            if let Some(sigma) = p.sigma_n_pa {
                c.set_target_stress(sigma)?;
            }
            let v_old = c.spec.shear_velocity_m_per_s;
            let v = match p.velocity {
                Velocity::Inherit => v_old,
                Velocity::Bagnold => v_old * (c.target_sigma_pa / sigma_old).sqrt(),
            };
            c.set_shear_velocity(v)?;
            let how = match (p.d_m, p.sigma_n_pa) {
                (Some(d), _) => format!("{} rescaled to d = {d} m", r.id),
                (None, Some(s)) => format!("{} at {s:.0} Pa", r.id),
                _ => r.id.clone(),
            };
            (c, format!("from {how}"))
        }
        (Start::Continue, None) => {
            return Err(Error::Config(format!(
                "paper point {} continues from a parent but is a root",
                p.id
            )))
        }
    })
}

fn run_point(
    p: &Point,
    parent: Option<(&ShearCell, &PointResult)>,
    key: &str,
    store: Option<&Store>,
    on_progress: OnProgress,
) -> Result<(ShearCell, PointResult)> {
    let wall = Instant::now();
    let mut obs = PointProgress {
        id: &p.id,
        on_progress,
    };
    let resumed = match store {
        Some(s) => s.load_point(&p.id, key)?,
        None => None,
    };
    let (mut cell, origin, run, search, trial, wall_before) = match resumed {
        Some(r) => {
            let (_, run, trial, origin, search, wall_before) = r.context;
            (
                r.cell,
                origin,
                run,
                search,
                Some((trial, r.state)),
                wall_before,
            )
        }
        None => {
            let (cell, origin) = start_cell(p, parent)?;
            let mut run = p.run;
            run.min_strain += cell.strain;
            run.max_strain += cell.strain;
            (cell, origin, run, None, None, 0.0)
        }
    };
    let mut ckpt = store.map(|s| {
        Checkpointer::new(s.point_path(&p.id), resume::POINT, s.policy()).stop_on(s.stop_flag())
    });
    let mut hook = |c: &ShearCell,
                    search: Option<&Search>,
                    trial: &RunSettings,
                    state: &mut RunState|
     -> Result<Control> {
        match &mut ckpt {
            Some(k) => {
                let w = wall_before + wall.elapsed().as_secs_f64();
                k.after_step(&(key, &run, trial, &origin, search, w), c, state)
            }
            None => Ok(Control::Continue),
        }
    };
    let interrupted = |cell: &ShearCell| {
        Error::Interrupted(format!(
            "{}: strain {:.2}, checkpoint written",
            p.id, cell.strain
        ))
    };
    let (summary, trials, converged, trial_path, profiles) = match p.target {
        Some((e, tol, max_trials)) => {
            let t = TargetSettings {
                void_ratio: e,
                tolerance: tol,
                max_trials,
                retrial: Some(p.retrial),
            };
            let mut search = search.unwrap_or_default();
            let found = target_from(
                &mut cell,
                &run,
                &t,
                &mut search,
                trial,
                |c, s, ts, st| hook(c, Some(s), ts, st),
                |_| {},
                &mut obs,
            )?;
            let Some(r) = found else {
                return Err(interrupted(&cell));
            };
            let path = r
                .trials
                .iter()
                .map(|t| (t.shear_velocity_m_per_s, t.void_ratio))
                .collect();
            (
                r.summary,
                r.trials.len(),
                Some(r.converged),
                path,
                r.profiles,
            )
        }
        None => {
            let mut state = match trial {
                Some((_, state)) => state,
                None => RunState::new(&cell, &run),
            };
            let summary = run_from(
                &mut cell,
                &run,
                &mut state,
                |c, st| hook(c, None, &run, st),
                &mut obs,
            )?;
            if summary.stop_reason == "interrupted" {
                return Err(interrupted(&cell));
            }
            let profiles = state.profiles(&cell, &run);
            (summary, 1, None, vec![], profiles)
        }
    };
    let result = PointResult {
        id: p.id.clone(),
        group: p.group,
        origin,
        d_m: cell.spec.d_m,
        particles: cell.sim.particles.len(),
        target_void_ratio: p.target.map(|t| t.0),
        trials,
        converged,
        trial_path,
        summary,
        wall_s: wall_before + wall.elapsed().as_secs_f64(),
        profiles: Some(profiles),
    };
    Ok((cell, result))
}
