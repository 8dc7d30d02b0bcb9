//! What a run tells the program that runs it, while it runs: a [`Progress`] of plain
//! numbers every [`PROGRESS_EVERY_STEPS`] steps and at each sample, and the cell after
//! every step (for snapshots, [`crate::shear::snapshot`]). The library draws nothing: the
//! command line turns progress into a bar or log lines (`src/cli/progress.rs`).
//!
//! An observer only reads: nothing it does changes the run's results.

use std::time::Instant;

use crate::error::Result;
use crate::measure::Sample;
use crate::scene::shear_cell::ShearCell;
use crate::shear::run::{RunSettings, MIN_WINDOW_STRAIN};

/// Steps between two calls of [`RunObserver::progress`]: often enough for a display on
/// a cell of any size (100 steps of 100 000 particles take about half a second), rarely
/// enough to cost nothing (a clock read and a few numbers).
pub const PROGRESS_EVERY_STEPS: u64 = 100;

/// Where a run is: the numbers a progress display shows.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct Progress {
    /// Nominal strain now, at the run's start, and the bounds of the stopping rule.
    pub strain: f64,
    pub start_strain: f64,
    pub min_strain: f64,
    pub max_strain: f64,
    /// Steps of this run so far (a resumed run's included), and the particles each step
    /// moves.
    pub steps: u64,
    pub particles: usize,
    /// Simulated time (s) and wall time since the run started (s; a resumed run's
    /// earlier sessions included).
    pub time_s: f64,
    pub wall_s: f64,
    /// The steady window passes the trend test.
    pub steady: bool,
    /// Strain where the averaging window starts (NaN before `min_strain`).
    pub window_from_strain: f64,
    /// The window's batch mean of e once it has one, else the latest sample's e (NaN
    /// before the first sample); its batch-means standard error (NaN without a mean).
    pub void_ratio: f64,
    pub void_ratio_stderr: f64,
    /// The same for the shear rate γ̇ (1/s).
    pub shear_rate_per_s: f64,
    pub shear_rate_per_s_stderr: f64,
    /// Standard error over mean of γ̇ and e (infinite before the window has a mean), and
    /// the tolerances the stopping rule holds them to.
    pub rel_err_shear_rate: f64,
    pub rel_err_void_ratio: f64,
    pub tol_shear_rate_rel: f64,
    pub tol_void_ratio_rel: f64,
}

/// Where a run is expected to stop (see [`Progress::expected_stop`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExpectedStop {
    pub strain: f64,
    /// By the stopping rule (estimated), not at `max_strain`.
    pub by_rule: bool,
}

impl Progress {
    /// The strain the run is expected to stop at. A batch-means error shrinks as one over
    /// the square root of the window's length, so a steady window of span s with relative
    /// errors r meets the tolerances t at about s·max(r/t)², and at least
    /// [`MIN_WINDOW_STRAIN`]; while the window is not steady (or has no error yet), and
    /// when that estimate lies beyond it, the run is expected at `max_strain`. An
    /// estimate, as the window can still move.
    pub fn expected_stop(&self) -> ExpectedStop {
        let at_max = ExpectedStop {
            strain: self.max_strain,
            by_rule: false,
        };
        let span = self.strain - self.window_from_strain;
        if !self.steady || span.is_nan() || span <= 0.0 {
            return at_max;
        }
        let need = (self.rel_err_shear_rate / self.tol_shear_rate_rel)
            .powi(2)
            .max((self.rel_err_void_ratio / self.tol_void_ratio_rel).powi(2));
        let end = self.window_from_strain + (span * need).max(MIN_WINDOW_STRAIN);
        match end.is_finite() && end < self.max_strain {
            true => ExpectedStop {
                strain: end.max(self.strain),
                by_rule: true,
            },
            false => at_max,
        }
    }

    /// Wall seconds left to [`Self::expected_stop`] at the strain rate so far (`None`
    /// before any strain has passed).
    pub fn eta_s(&self) -> Option<f64> {
        let done = self.strain - self.start_strain;
        let rate = done / self.wall_s;
        (done > 0.0 && rate.is_finite() && rate > 0.0)
            .then(|| (self.expected_stop().strain - self.strain).max(0.0) / rate)
    }

    /// Particle-steps per wall second so far.
    pub fn particle_steps_per_s(&self) -> f64 {
        self.steps as f64 * self.particles as f64 / self.wall_s
    }

    /// The share of the run done, against the expected stop, in [0, 1].
    pub fn fraction(&self) -> f64 {
        let total = self.expected_stop().strain - self.start_strain;
        ((self.strain - self.start_strain) / total).clamp(0.0, 1.0)
    }
}

/// Sees a run while it runs. Every method has a default that does nothing.
pub trait RunObserver {
    /// After every step: the cell as the step left it. An error ends the run with it.
    fn after_step(&mut self, _cell: &ShearCell) -> Result<()> {
        Ok(())
    }
    /// Every [`PROGRESS_EVERY_STEPS`] steps.
    fn progress(&mut self, _p: &Progress) {}
    /// After each sample, with the progress it brought.
    fn sample(&mut self, _s: &Sample, _p: &Progress) {}
}

/// No observer.
impl RunObserver for () {}

/// Two observers, each told everything (the first first).
impl<A: RunObserver, B: RunObserver> RunObserver for (A, B) {
    fn after_step(&mut self, cell: &ShearCell) -> Result<()> {
        self.0.after_step(cell)?;
        self.1.after_step(cell)
    }
    fn progress(&mut self, p: &Progress) {
        self.0.progress(p);
        self.1.progress(p);
    }
    fn sample(&mut self, s: &Sample, p: &Progress) {
        self.0.sample(s, p);
        self.1.sample(s, p);
    }
}

impl<T: RunObserver + ?Sized> RunObserver for &mut T {
    fn after_step(&mut self, cell: &ShearCell) -> Result<()> {
        (**self).after_step(cell)
    }
    fn progress(&mut self, p: &Progress) {
        (**self).progress(p)
    }
    fn sample(&mut self, s: &Sample, p: &Progress) {
        (**self).sample(s, p)
    }
}

/// A closure that sees every sample, as [`crate::shear::run::run_to_steady`] takes.
pub struct OnSample<F>(pub F);

impl<F: FnMut(&Sample, &Progress)> RunObserver for OnSample<F> {
    fn sample(&mut self, s: &Sample, p: &Progress) {
        (self.0)(s, p)
    }
}

/// The window's statistics at a sample, as the run loop has them.
pub(crate) struct Window {
    pub steady: bool,
    pub from_strain: f64,
    /// (mean, standard error) of γ̇ and e over the window; NaN before it has them.
    pub shear_rate: (f64, f64),
    pub void_ratio: (f64, f64),
}

/// Keeps the run's [`Progress`] and calls the observer: the run loop's one hook.
pub(crate) struct Tracker {
    wall: Instant,
    wall_before: f64,
    steps0: u64,
    last: Progress,
}

impl Tracker {
    /// The tracker of a run that started at `start_strain` and step `steps0`, with
    /// `wall_before` seconds of earlier sessions and the progress at its last sample
    /// (`None` for a new run).
    pub fn new(
        cell: &ShearCell,
        settings: &RunSettings,
        start_strain: f64,
        steps0: u64,
        wall_before: f64,
        last: Option<Progress>,
    ) -> Self {
        Self {
            wall: Instant::now(),
            wall_before,
            steps0,
            last: last.unwrap_or(Progress {
                strain: cell.strain,
                start_strain,
                min_strain: settings.min_strain,
                max_strain: settings.max_strain,
                steps: 0,
                particles: cell.sim.particles.len(),
                time_s: cell.sim.time,
                wall_s: 0.0,
                steady: false,
                window_from_strain: f64::NAN,
                void_ratio: f64::NAN,
                void_ratio_stderr: f64::NAN,
                shear_rate_per_s: f64::NAN,
                shear_rate_per_s_stderr: f64::NAN,
                rel_err_shear_rate: f64::INFINITY,
                rel_err_void_ratio: f64::INFINITY,
                tol_shear_rate_rel: settings.tol_shear_rate_rel,
                tol_void_ratio_rel: settings.tol_void_ratio_rel,
            }),
        }
    }

    fn refresh(&mut self, cell: &ShearCell) {
        let p = &mut self.last;
        p.strain = cell.strain;
        p.steps = cell.sim.steps - self.steps0;
        p.time_s = cell.sim.time;
        p.wall_s = self.wall_before + self.wall.elapsed().as_secs_f64();
    }

    /// After each step.
    pub fn step(&mut self, cell: &ShearCell, obs: &mut dyn RunObserver) -> Result<()> {
        obs.after_step(cell)?;
        if (cell.sim.steps - self.steps0).is_multiple_of(PROGRESS_EVERY_STEPS) {
            self.refresh(cell);
            obs.progress(&self.last);
        }
        Ok(())
    }

    /// After each sample; returns the progress it brought.
    pub fn sample(
        &mut self,
        cell: &ShearCell,
        s: &Sample,
        w: &Window,
        obs: &mut dyn RunObserver,
    ) -> Progress {
        self.refresh(cell);
        let p = &mut self.last;
        p.steady = w.steady;
        p.window_from_strain = w.from_strain;
        let pick = |(mean, err): (f64, f64), latest: f64| match mean.is_finite() {
            true => (mean, err),
            false => (latest, f64::NAN),
        };
        (p.shear_rate_per_s, p.shear_rate_per_s_stderr) = pick(w.shear_rate, s.shear_rate_per_s);
        (p.void_ratio, p.void_ratio_stderr) = pick(w.void_ratio, s.void_ratio);
        let rel = |(mean, err): (f64, f64)| match mean.is_finite() {
            true => (err / mean).abs(),
            false => f64::INFINITY,
        };
        p.rel_err_shear_rate = rel(w.shear_rate);
        p.rel_err_void_ratio = rel(w.void_ratio);
        obs.sample(s, &self.last);
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn progress() -> Progress {
        Progress {
            strain: 5.0,
            start_strain: 0.0,
            min_strain: 3.0,
            max_strain: 40.0,
            steps: 1000,
            particles: 500,
            time_s: 1.0,
            wall_s: 10.0,
            steady: true,
            window_from_strain: 3.0,
            void_ratio: 1.0,
            void_ratio_stderr: 0.01,
            shear_rate_per_s: 10.0,
            shear_rate_per_s_stderr: 0.1,
            rel_err_shear_rate: 0.01,
            rel_err_void_ratio: 0.01,
            tol_shear_rate_rel: 0.01,
            tol_void_ratio_rel: 0.005,
        }
    }

    #[test]
    fn the_expected_stop_follows_the_errors_and_max_strain() {
        let p = progress();
        // Span 2, e's error twice its tolerance: a window 4× as long, 8, from strain 3.
        assert_eq!(
            p.expected_stop(),
            ExpectedStop {
                strain: 11.0,
                by_rule: true
            }
        );
        // Strain 5 in 10 s: 0.5 per s, 6 strain to go.
        assert!((p.eta_s().unwrap() - 12.0).abs() < 1e-12);
        assert_eq!(p.particle_steps_per_s(), 50_000.0);
        let transient = Progress { steady: false, ..p };
        assert_eq!(transient.expected_stop().strain, 40.0);
        let noisy = Progress {
            rel_err_void_ratio: 0.05,
            ..p
        };
        assert!(!noisy.expected_stop().by_rule);
        let fresh = Progress {
            strain: 0.0,
            wall_s: 0.0,
            steady: false,
            ..p
        };
        assert_eq!(fresh.eta_s(), None);
    }
}
