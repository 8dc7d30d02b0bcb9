//! Void-ratio targeting: the shear velocity V that gives a target void ratio at the
//! profile's stress (the paper found it by trial and error).
//!
//! Each trial runs the cell to a steady answer (the run rules of [`crate::shear::run`]),
//! continuing from the previous trial's state so the start-up is paid once. e rises with
//! V at fixed σn, so the search is a Newton step in log V with the slope de/dln V fitted
//! by least squares over all trials (single windows are noisy), started by a
//! factor-1.5 step and limited to a factor 2 per trial; it stops when |e − target| is
//! within the tolerance, or after `max_trials`.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::measure::profiles::Profiles;
use crate::scene::shear_cell::ShearCell;
use crate::shear::observe::RunObserver;
use crate::shear::run::{run_from, Control, RunSettings, RunState, Summary};

#[derive(Clone, Copy, Debug)]
pub struct TargetSettings {
    pub void_ratio: f64,
    pub tolerance: f64,
    pub max_trials: usize,
    /// Run settings of the trials after the first, strains counted from each trial's
    /// start (`None`: the first trial's settings, again from each start). A trial that
    /// continues from a steady state needs a shorter settling than a fresh packing.
    pub retrial: Option<RunSettings>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Trial {
    pub shear_velocity_m_per_s: f64,
    pub void_ratio: f64,
    pub void_ratio_stderr: f64,
    pub gamma_dot_d_m_per_s: f64,
    pub steady: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct TargetResult {
    pub target_void_ratio: f64,
    pub tolerance: f64,
    pub converged: bool,
    /// V of the reported trial: the converged one, or else the closest to the target.
    pub shear_velocity_m_per_s: f64,
    pub trials: Vec<Trial>,
    /// Index into `trials` of the reported trial.
    pub best_trial: usize,
    /// The reported trial's full summary.
    pub summary: Summary,
    /// The reported trial's profiles across the gap (not in `target.json`).
    #[serde(skip)]
    pub profiles: Profiles,
}

/// Where a search is between trials: the trials so far, the closest one, and the
/// (ln V, e) points the slope is fitted to. With the current trial's settings and
/// [`RunState`] it is what a checkpoint of a search holds.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Search {
    pub trials: Vec<Trial>,
    best: Option<(usize, Summary, Profiles)>,
    points: Vec<(f64, f64)>,
}

/// A trial under way: its run rules (strains from the search's start) and its state.
pub type TrialState = (RunSettings, RunState);

/// Search V for `t.void_ratio`, starting from the cell's current V.
pub fn target_void_ratio(
    cell: &mut ShearCell,
    run: &RunSettings,
    t: &TargetSettings,
    on_trial: impl FnMut(&Trial),
) -> Result<TargetResult> {
    target_observed(cell, run, t, on_trial, &mut ())
}

/// [`target_void_ratio`] with an observer of every trial's run
/// ([`crate::shear::run::run_observed`]).
pub fn target_observed(
    cell: &mut ShearCell,
    run: &RunSettings,
    t: &TargetSettings,
    on_trial: impl FnMut(&Trial),
    obs: &mut dyn RunObserver,
) -> Result<TargetResult> {
    let result = target_from(
        cell,
        run,
        t,
        &mut Search::default(),
        None,
        |_, _, _, _| Ok(Control::Continue),
        on_trial,
        obs,
    )?;
    Ok(result.expect("the hook never stops the search"))
}

/// Continue a search from `search` and, if a trial was under way, its settings and state
/// (a checkpoint's). `after_step` sees the cell, the search, the trial's settings and
/// state after each step (a checkpoint is written there); when it returns
/// [`Control::Stop`] the search stops and returns `None`. `obs` observes every trial's
/// run ([`run_from`]).
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn target_from(
    cell: &mut ShearCell,
    run: &RunSettings,
    t: &TargetSettings,
    search: &mut Search,
    mut trial: Option<TrialState>,
    mut after_step: impl FnMut(&ShearCell, &Search, &RunSettings, &mut RunState) -> Result<Control>,
    mut on_trial: impl FnMut(&Trial),
    obs: &mut dyn RunObserver,
) -> Result<Option<TargetResult>> {
    if !(t.void_ratio.is_finite() && t.void_ratio > 0.0) {
        return Err(Error::invalid(
            "--void-ratio",
            t.void_ratio,
            "a void ratio > 0",
        ));
    }
    if !(t.tolerance.is_finite() && t.tolerance > 0.0) {
        return Err(Error::invalid("--tolerance", t.tolerance, "a value > 0"));
    }
    loop {
        let v = cell.spec.shear_velocity_m_per_s;
        let (settings, mut state) = trial.take().unwrap_or_else(|| {
            // Later trials continue from the previous state: the transient to discard is
            // the change of V, not the start-up.
            let mut settings = *run;
            if !search.trials.is_empty() {
                settings = t.retrial.unwrap_or(*run);
                settings.min_strain += cell.strain;
                settings.max_strain += cell.strain;
            }
            (settings, RunState::new(cell, &settings))
        });
        let summary = run_from(
            cell,
            &settings,
            &mut state,
            |c, s| after_step(c, search, &settings, s),
            &mut *obs,
        )?;
        if summary.stop_reason == "interrupted" {
            return Ok(None);
        }
        let Search {
            trials,
            best,
            points,
        } = search;
        let trial = Trial {
            shear_velocity_m_per_s: v,
            void_ratio: summary.void_ratio,
            void_ratio_stderr: summary.void_ratio_stderr,
            gamma_dot_d_m_per_s: summary.gamma_dot_d_m_per_s,
            steady: summary.steady,
        };
        on_trial(&trial);
        trials.push(trial);
        points.push((v.ln(), summary.void_ratio));
        let miss = t.void_ratio - summary.void_ratio;
        let closer = best
            .as_ref()
            .is_none_or(|(_, b, _)| miss.abs() < (t.void_ratio - b.void_ratio).abs());
        if closer {
            *best = Some((trials.len() - 1, summary, state.profiles(cell, &settings)));
        }
        if miss.abs() <= t.tolerance || trials.len() >= t.max_trials {
            // Not converged: report the trial closest to the target, not the last one
            // (single windows scatter by ±0.01–0.03 in e).
            let (k, summary, profiles) = best.take().expect("one trial has run");
            return Ok(Some(TargetResult {
                target_void_ratio: t.void_ratio,
                tolerance: t.tolerance,
                converged: miss.abs() <= t.tolerance,
                shear_velocity_m_per_s: trials[k].shear_velocity_m_per_s,
                trials: std::mem::take(trials),
                best_trial: k,
                summary,
                profiles,
            }));
        }
        // Slope de/dln V by least squares over all trials so far (a two-point secant
        // chases the noise of single windows), then a Newton step from the last point.
        let step = {
            let n = points.len() as f64;
            let (ml, me) = points
                .iter()
                .fold((0.0, 0.0), |(a, b), &(l, e)| (a + l / n, b + e / n));
            let sxx: f64 = points.iter().map(|&(l, _)| (l - ml).powi(2)).sum();
            let sxy: f64 = points.iter().map(|&(l, e)| (l - ml) * (e - me)).sum();
            let slope = sxy / sxx;
            if points.len() >= 2 && sxx > 0.0 && slope.is_finite() && slope > 0.0 {
                miss / slope
            } else {
                miss.signum() * 1.5f64.ln()
            }
        };
        // At most a factor 2 per trial: e(V) is noisy and flattens at high V, where a
        // long secant step would throw the cell into violent impacts.
        let step = step.clamp(-(2.0f64.ln()), 2.0f64.ln());
        cell.set_shear_velocity(v * step.exp())?;
    }
}
