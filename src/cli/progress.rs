//! Progress a person can read, on stderr: a bar on a terminal, plain lines at a fixed
//! interval (`--progress-every`, 10 s by default) when stderr is not one (a cluster
//! log), nothing with `--quiet`. The numbers come from the library's
//! [`Progress`](bagnold::shear::observe::Progress); this file only draws them.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use bagnold::measure::Sample;
use bagnold::paper::PointResult;
use bagnold::shear::observe::{Progress, RunObserver};
use indicatif::{ProgressBar, ProgressStyle};

/// The progress options every long command takes.
#[derive(clap::Args, Debug, Clone)]
pub struct ProgressArgs {
    /// No progress bar and no progress lines (results, warnings and errors still print).
    #[arg(long, short)]
    pub quiet: bool,
    /// Seconds between progress lines when stderr is not a terminal (0: at every report,
    /// every 100 steps and every sample).
    #[arg(
        long,
        default_value_t = 10.0,
        value_name = "SECONDS",
        allow_negative_numbers = true,
        value_parser = seconds
    )]
    pub progress_every: f64,
}

/// `--progress-every SECONDS`: finite and >= 0, refused when the flags are read (before a
/// profile is loaded or a cell built).
fn seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Ok(_) => Err("a finite number of seconds >= 0".into()),
        Err(e) => Err(format!("a finite number of seconds >= 0 ({e})")),
    }
}

/// Bar positions per whole run.
const BAR_LEN: u64 = 1000;

enum Mode {
    Bar(ProgressBar),
    Lines {
        every: Duration,
        last: Option<Instant>,
    },
    Quiet,
}

impl Mode {
    /// The mode for these options; `show` false is as `--quiet` (a profile's
    /// `output.progress = false`).
    fn new(a: &ProgressArgs, show: bool) -> bagnold::Result<Self> {
        let s = a.progress_every;
        if !(s.is_finite() && s >= 0.0) {
            return Err(bagnold::Error::invalid(
                "--progress-every",
                s,
                "a number of seconds >= 0",
            ));
        }
        Ok(if a.quiet || !show {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(BAR_LEN);
            bar.set_style(
                ProgressStyle::with_template("{prefix} [{bar:25}] {msg}")
                    .expect("static template")
                    .progress_chars("=> "),
            );
            Mode::Bar(bar)
        } else {
            Mode::Lines {
                every: Duration::from_secs_f64(s),
                last: None,
            }
        })
    }

    /// Show `fraction` done and `msg` (a line on stderr when one is due).
    fn show(&mut self, prefix: &str, fraction: f64, msg: impl FnOnce() -> String) {
        match self {
            Mode::Bar(bar) => {
                bar.set_position((fraction * BAR_LEN as f64) as u64);
                bar.set_message(msg());
            }
            Mode::Lines { every, last } => {
                if last.is_none_or(|t| t.elapsed() >= *every) {
                    *last = Some(Instant::now());
                    eprintln!("{prefix}: {}", msg());
                }
            }
            Mode::Quiet => {}
        }
    }

    /// Print a result line on stdout, above the bar if there is one (the bar steps
    /// aside: its own `println` would write to stderr, and a redirected stdout lose it).
    fn println(&self, line: &str) {
        match self {
            Mode::Bar(bar) => bar.suspend(|| println!("{line}")),
            _ => println!("{line}"),
        }
    }

    /// A line on stderr, above the bar if there is one.
    fn eprintln(&self, line: &str) {
        match self {
            Mode::Bar(bar) => bar.suspend(|| eprintln!("{line}")),
            _ => eprintln!("{line}"),
        }
    }

    fn finish(&self) {
        if let Mode::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}

/// `1h 02m`, `2m 05s`, `45s`.
fn duration(s: f64) -> String {
    let s = s.round() as u64;
    match (s / 3600, s % 3600 / 60, s % 60) {
        (0, 0, sec) => format!("{sec}s"),
        (0, m, sec) => format!("{m}m {sec:02}s"),
        (h, m, _) => format!("{h}h {m:02}m"),
    }
}

/// A mean with its error when the window has one, else the latest sample's value.
fn value(v: f64, err: f64, unit: &str) -> String {
    match (v.is_finite(), err.is_finite()) {
        (false, _) => "–".into(),
        (true, true) => format!("{v:.4} ± {err:.4}{unit}"),
        (true, false) => format!("{v:.4}{unit} (sample)"),
    }
}

/// One run's progress in words: strain done of the expected stop, speed, e and γ̇ with
/// their errors, the window's state and the time left.
pub fn describe(p: &Progress) -> String {
    let stop = p.expected_stop();
    let speed = match p.wall_s > 0.0 {
        true => format!("{:.3e}", p.particle_steps_per_s()),
        false => "–".into(),
    };
    let eta = match p.eta_s() {
        Some(s) if stop.by_rule => format!("ETA {} to the stopping rule (estimated)", duration(s)),
        Some(s) => format!("ETA {} to max_strain", duration(s)),
        None => "ETA –".into(),
    };
    format!(
        "strain {:.2} of {}{:.2} ({:.0} %), {speed} particle-steps/s, e = {}, γ̇ = {}, {}, {eta}",
        p.strain,
        if stop.by_rule { "~" } else { "max " },
        stop.strain,
        100.0 * p.fraction(),
        value(p.void_ratio, p.void_ratio_stderr, ""),
        value(p.shear_rate_per_s, p.shear_rate_per_s_stderr, " /s"),
        if p.steady { "steady" } else { "transient" },
    )
}

struct RunState {
    mode: Mode,
    prefix: String,
}

/// The progress of `run` and `target`: observes the run (through `&Reporter`).
pub struct Reporter {
    /// The profile's name, for the interruption message.
    name: String,
    state: Mutex<RunState>,
}

impl Reporter {
    pub fn new(name: &str, a: &ProgressArgs, show: bool) -> bagnold::Result<Self> {
        let mode = Mode::new(a, show)?;
        if let Mode::Bar(bar) = &mode {
            bar.set_prefix(name.to_string());
        }
        Ok(Self {
            name: name.to_string(),
            state: Mutex::new(RunState {
                mode,
                prefix: name.to_string(),
            }),
        })
    }

    fn state(&self) -> std::sync::MutexGuard<'_, RunState> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The label in front of the bar or each line.
    pub fn set_prefix(&self, prefix: String) {
        let mut s = self.state();
        if let Mode::Bar(bar) = &s.mode {
            bar.set_prefix(prefix.clone());
        }
        s.prefix = prefix;
    }

    /// A result line on stdout (above the bar).
    pub fn println(&self, line: &str) {
        self.state().mode.println(line);
    }

    /// Clear the bar.
    pub fn finish(&self) {
        self.state().mode.finish();
    }

    fn show(&self, p: &Progress) {
        let mut s = self.state();
        let RunState { mode, prefix } = &mut *s;
        mode.show(prefix, p.fraction(), || describe(p));
    }
}

impl RunObserver for &Reporter {
    fn progress(&mut self, p: &Progress) {
        self.show(p);
    }
    fn sample(&mut self, s: &Sample, p: &Progress) {
        super::at(format!(
            "{}: strain {:.2} of at most {:.1} ({})",
            self.name,
            s.strain,
            p.max_strain,
            if p.steady { "steady" } else { "transient" }
        ));
        self.show(p);
    }
}

struct PlanState {
    mode: Mode,
    /// Points ended, and of them those complete before (not run by this command).
    done: usize,
    skipped: usize,
    running: BTreeMap<String, Progress>,
}

/// The progress of `paper` and `sweep`: points done of the total, the running points'
/// strain and speed, and an ETA from the share of the points run so far (rough: points
/// differ in cost; points complete before this command are left out of it).
pub struct PlanReporter {
    label: String,
    total: std::sync::atomic::AtomicUsize,
    wall: Instant,
    state: Mutex<PlanState>,
}

impl PlanReporter {
    /// `label` in front of the bar or each line; `show` false is as `--quiet`.
    pub fn new(label: &str, a: &ProgressArgs, show: bool) -> bagnold::Result<Self> {
        let mode = Mode::new(a, show)?;
        if let Mode::Bar(bar) = &mode {
            bar.set_prefix(label.to_string());
        }
        Ok(Self {
            label: label.to_string(),
            total: 0.into(),
            wall: Instant::now(),
            state: Mutex::new(PlanState {
                mode,
                done: 0,
                skipped: 0,
                running: BTreeMap::new(),
            }),
        })
    }

    /// The plan's point count.
    pub fn set_total(&self, total: usize) {
        self.total
            .store(total, std::sync::atomic::Ordering::Relaxed);
    }

    fn total(&self) -> usize {
        self.total.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn state(&self) -> std::sync::MutexGuard<'_, PlanState> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A running point's progress (from any worker).
    pub fn progress(&self, id: &str, p: &Progress) {
        let mut s = self.state();
        s.running.insert(id.to_string(), *p);
        self.show(&mut s);
    }

    /// A point ended (`ran`: run by this command, not complete before): the count, and
    /// the result line `line` makes of it (given the points ended, this one included) on
    /// stdout, above the bar.
    pub fn ended(&self, id: &str, ran: bool, line: impl FnOnce(usize) -> Option<String>) {
        let mut s = self.state();
        s.running.remove(id);
        s.done += 1;
        s.skipped += usize::from(!ran);
        if let Some(line) = line(s.done) {
            s.mode.println(&line);
        }
        self.show(&mut s);
    }

    /// A line on stderr (above the bar).
    pub fn eprintln(&self, line: &str) {
        self.state().mode.eprintln(line);
    }

    /// A finished paper point: its line (not with `--quiet`), and the count.
    pub fn done(&self, r: &PointResult) {
        let quiet = matches!(self.state().mode, Mode::Quiet);
        let sm = &r.summary;
        let line = |done| {
            format!(
            "[{:>2}/{}] {:<22} e = {:.3} ± {:.3}  γ̇d = {:.4} m/s  σn(lid) = {:.0} Pa  V = {:.2} m/s  {:.0} s  ({:.0} s in)",
            done,
            self.total(),
            r.id,
            sm.void_ratio,
            sm.void_ratio_stderr,
            sm.gamma_dot_d_m_per_s,
            sm.lid_stress_time_avg_pa,
            sm.shear_velocity_m_per_s,
            r.wall_s,
            self.wall.elapsed().as_secs_f64()
        )
        };
        self.ended(&r.id, true, |done| (!quiet).then(|| line(done)));
    }

    pub fn finish(&self) {
        self.state().mode.finish();
    }

    fn show(&self, s: &mut PlanState) {
        let running: f64 = s.running.values().map(|p| p.fraction()).sum();
        let total = self.total();
        let fraction = ((s.done as f64 + running) / total.max(1) as f64).clamp(0.0, 1.0);
        // The share of the points this command runs, done: the ETA's measure.
        let to_run = total.saturating_sub(s.skipped).max(1) as f64;
        let ran = ((s.done - s.skipped) as f64 + running) / to_run;
        let wall = self.wall.elapsed().as_secs_f64();
        let speed: f64 = s
            .running
            .values()
            .map(|p| p.particle_steps_per_s())
            .filter(|v| v.is_finite())
            .sum();
        let PlanState {
            mode,
            done,
            running,
            ..
        } = s;
        mode.show(&self.label, fraction, || {
            // Below 1 % the share done says nothing yet of the time left.
            let eta = match ran >= 0.01 {
                true => format!(
                    "ETA ~{} (from the share done)",
                    duration(wall * (1.0 - ran).max(0.0) / ran)
                ),
                false => "ETA –".into(),
            };
            let speed = match running.is_empty() || speed == 0.0 {
                true => "–".into(),
                false => format!("{speed:.3e}"),
            };
            let mut now: Vec<String> = running
                .iter()
                .take(3)
                .map(|(id, p)| {
                    format!(
                        "{id} strain {:.2} of {:.2}",
                        p.strain,
                        p.expected_stop().strain
                    )
                })
                .collect();
            if running.len() > 3 {
                now.push(format!("{} more", running.len() - 3));
            }
            format!(
                "{done}/{total} points done, {:.0} %, {speed} particle-steps/s, {eta}; running: {}",
                100.0 * fraction,
                if now.is_empty() {
                    "–".into()
                } else {
                    now.join(", ")
                }
            )
        });
    }
}
