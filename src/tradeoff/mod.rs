//! Speed against accuracy (`bagnold tradeoff`): the settings that trade one for the other,
//! swept on the seed cell at a dense and a collisional state, each setting's error against
//! a converged reference beside its cost.
//!
//! The plan, stated once:
//! - **states**: dense (`profiles/table2-e.toml`, e ≈ 0.83, 950 Pa) and collisional
//!   (`profiles/table3-a.toml`, e ≈ 1.18, 25 kPa), compiled in so the command runs from
//!   any folder;
//! - **axes**: `time.steps_per_contact` at the default skin, `time.skin_d` at the default
//!   resolution (one axis at a time, the default setting shared), the averaging length
//!   (read from the default setting's time series, no extra run), and `time.precision`
//!   (`mixed`, the law in f32 lanes, at the default resolution and skin);
//! - **every run of a state has the same window** (its `[measure]` block, with the
//!   stopping tolerances set to 1e-9 so no setting stops early): errors and costs compare
//!   like with like;
//! - **the reference** is the finest resolution at the default skin, averaged over a
//!   window twice as long (full plan); its own standard error enters every comparison;
//! - **realisations**: every setting runs [`Grid::realisations`] times, from packings of
//!   different seeds (`particles.seed` + 0, 1, …), so a setting's error is the mean over
//!   independent realisations and its standard error comes from their spread as well as
//!   from each run's batch means (the larger of the two, [`analysis`]): a setting's
//!   systematic error is told apart from realisation scatter, which the batch means of one
//!   run do not see (the full plan with one realisation showed skins, which cannot change
//!   the physics, differing by 5.5 % in γ̇d at 2–7 of their batch-means errors);
//! - every run is a point of a sweep folder (`OUT/dense/`, `OUT/collisional/`,
//!   [`crate::shear::sweep::folder`]), so a re-run skips finished points and a failed
//!   point (a resolution too coarse to be stable) is a result, recorded in its
//!   `error.json`.
//!
//! [`analysis`] turns the runs into errors, costs, the Pareto front and the recommended
//! setting; [`report`] writes them; `chart` draws them (feature `charts`).

pub mod analysis;
#[cfg(feature = "charts")]
pub mod chart;
pub mod report;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::engine::sim::Precision;
use crate::error::{Error, Result};
use crate::shear::profile::{self, Profile};
use crate::shear::sweep::folder::{run_point, Outcome, Plan as FolderPlan};
use crate::shear::sweep::{Point, Sweep};

/// The dense state's profile (Table 2 row E), compiled in.
pub const DENSE_PROFILE: &str = include_str!("../../profiles/table2-e.toml");
/// The collisional state's profile (Table 3 row A), compiled in.
pub const COLLISIONAL_PROFILE: &str = include_str!("../../profiles/table3-a.toml");

/// The default resolution and skin (`profiles/` leave them unset: [`crate::shear::profile::TimeSpec`]).
pub const DEFAULT_STEPS_PER_CONTACT: f64 = crate::scene::shear_cell::DEFAULT_STEPS_PER_CONTACT;
/// See [`DEFAULT_STEPS_PER_CONTACT`].
pub const DEFAULT_SKIN_D: f64 = 0.15;

/// What can be swept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Axis {
    /// `time.steps_per_contact`.
    StepsPerContact,
    /// `time.skin_d`.
    Skin,
    /// The averaging length (from the default setting's time series).
    Averaging,
    /// `time.precision`: the law in f32 lanes (`mixed`) at the default resolution and
    /// skin, beside the default's f64.
    Precision,
}

impl Axis {
    /// The axes `--only` accepts, by name.
    pub const NAMES: &'static str = "steps-per-contact, skin, averaging or precision";

    /// The axis named `s` on the command line.
    pub fn parse(s: &str) -> Result<Axis> {
        match s {
            "steps-per-contact" => Ok(Axis::StepsPerContact),
            "skin" => Ok(Axis::Skin),
            "averaging" => Ok(Axis::Averaging),
            "precision" => Ok(Axis::Precision),
            other => Err(Error::invalid("--only", other, Self::NAMES)),
        }
    }
}

/// One setting of the swept keys.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    /// `time.steps_per_contact`.
    pub steps_per_contact: f64,
    /// `time.skin_d`.
    pub skin_d: f64,
    /// `time.precision`.
    pub precision: Precision,
    /// This setting is the reference (averaged over the longer window).
    pub reference: bool,
}

impl Setting {
    /// The default setting.
    pub fn is_default(&self) -> bool {
        self.steps_per_contact == DEFAULT_STEPS_PER_CONTACT
            && self.skin_d == DEFAULT_SKIN_D
            && self.precision == Precision::F64
    }

    /// `spc=35 skin=0.15` (and ` mixed` for the law in f32 lanes).
    pub fn label(&self) -> String {
        let mut s = format!("spc={} skin={}", self.steps_per_contact, self.skin_d);
        if self.precision != Precision::F64 {
            s.push(' ');
            s.push_str(self.precision.name());
        }
        s
    }
}

/// The values of each axis, and the runs' windows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Resolutions swept at the default skin; the largest is the reference.
    pub steps_per_contact: Vec<f64>,
    /// Skins swept at the default resolution.
    pub skin_d: Vec<f64>,
    /// The reference's window is this many times as long as the others' (it starts at the
    /// same strain).
    pub reference_window_factor: f64,
    /// Runs of each setting, from packings of different seeds.
    pub realisations: usize,
}

impl Grid {
    /// The full plan's values (the issue's: 5 to 200 steps per contact, skin 0.05–0.5 d).
    pub fn full() -> Self {
        Self {
            steps_per_contact: vec![5.0, 10.0, 20.0, 35.0, 50.0, 100.0, 200.0],
            skin_d: vec![0.05, 0.1, 0.15, 0.25, 0.35, 0.5],
            reference_window_factor: 2.0,
            realisations: 3,
        }
    }

    /// The quick plan's values: a smoke run of every part in about a minute, whose errors
    /// are transients and noise, not the settings' (its windows are a few strain long).
    pub fn quick() -> Self {
        Self {
            steps_per_contact: vec![10.0, 20.0, 35.0, 100.0],
            skin_d: vec![0.1, 0.15, 0.3],
            reference_window_factor: 2.0,
            realisations: 2,
        }
    }
}

/// A state of the plan: its base profile (quick windows applied) and its settings.
#[derive(Clone, Debug)]
pub struct StatePlan {
    /// "dense" or "collisional": also its folder's name.
    pub name: &'static str,
    /// The base profile, with the plan's window.
    pub base: Profile,
    /// The settings run, in order.
    pub settings: Vec<Setting>,
    /// Runs of each setting: setting `k`'s realisation `r` is the sweep's point
    /// `k * realisations + r`.
    pub realisations: usize,
    /// The sweep that runs them.
    pub sweep: Sweep,
}

impl StatePlan {
    /// The folder of this state's sweep under the tradeoff's folder `out`.
    pub fn dir(&self, out: &Path) -> PathBuf {
        out.join(self.name)
    }

    /// Index of the reference setting.
    pub fn reference(&self) -> usize {
        self.settings
            .iter()
            .position(|s| s.reference)
            .expect("a plan has a reference")
    }

    /// The sweep's points of setting `k`, one per realisation.
    pub fn points_of(&self, k: usize) -> std::ops::Range<usize> {
        k * self.realisations..(k + 1) * self.realisations
    }

    /// Index of the default setting, if it is run.
    pub fn default_setting(&self) -> Option<usize> {
        self.settings
            .iter()
            .position(|s| s.is_default() && !s.reference)
    }
}

/// The whole plan.
#[derive(Clone, Debug)]
pub struct TradeoffPlan {
    /// The quick plan.
    pub quick: bool,
    /// The axes run.
    pub axes: Vec<Axis>,
    /// The grid.
    pub grid: Grid,
    /// Both states.
    pub states: Vec<StatePlan>,
}

/// The window overrides of the quick plan, per state: short, so the whole plan runs in
/// about a minute (the dense state costs ≈ 45× more steps per strain than the collisional
/// one: V is 45× smaller and dt only (45)^(1/5) ≈ 2.1× larger).
fn quick_window(name: &str) -> [&'static str; 3] {
    match name {
        "dense" => [
            "measure.min_strain=0.5",
            "measure.max_strain=2.0",
            "measure.sample_every_strain=0.05",
        ],
        _ => [
            "measure.min_strain=2.0",
            "measure.max_strain=12.0",
            "measure.sample_every_strain=0.2",
        ],
    }
}

/// The plan: `quick` or full, restricted to `only` (all axes when empty).
pub fn plan(quick: bool, only: &[Axis]) -> Result<TradeoffPlan> {
    let grid = if quick { Grid::quick() } else { Grid::full() };
    let axes = if only.is_empty() {
        vec![
            Axis::StepsPerContact,
            Axis::Skin,
            Axis::Averaging,
            Axis::Precision,
        ]
    } else {
        only.to_vec()
    };
    let mut states = Vec::new();
    for (name, text) in [
        ("dense", DENSE_PROFILE),
        ("collisional", COLLISIONAL_PROFILE),
    ] {
        let mut overrides: Vec<String> = vec![
            // Every setting runs the whole window: no early stop.
            "measure.tol_shear_rate_rel=1e-9".into(),
            "measure.tol_void_ratio_rel=1e-9".into(),
            "output.progress=false".into(),
        ];
        if quick {
            overrides.extend(quick_window(name).iter().map(|s| s.to_string()));
        }
        let base = profile::parse(text, &overrides).map_err(|e| Error::caused("tradeoff", e))?;
        let settings = settings(&grid, &axes);
        let realisations = grid.realisations.max(1);
        let sweep = sweep_of(&base, &settings, grid.reference_window_factor, realisations)?;
        states.push(StatePlan {
            name,
            base,
            settings,
            realisations,
            sweep,
        });
    }
    Ok(TradeoffPlan {
        quick,
        axes,
        grid,
        states,
    })
}

/// The settings the axes need: the reference always, the resolution axis at the default
/// skin, the skin axis at the default resolution, the averaging axis the default setting.
fn settings(grid: &Grid, axes: &[Axis]) -> Vec<Setting> {
    let finest = grid
        .steps_per_contact
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let mut out = vec![Setting {
        steps_per_contact: finest,
        skin_d: DEFAULT_SKIN_D,
        precision: Precision::F64,
        reference: true,
    }];
    let mut add = |steps_per_contact: f64, skin_d: f64, precision: Precision| {
        let s = Setting {
            steps_per_contact,
            skin_d,
            precision,
            reference: false,
        };
        // The reference has a longer window, so in the full plan the finest resolution
        // also runs with the others' window (it is a setting like the others).
        if !out.contains(&s) {
            out.push(s);
        }
    };
    for axis in axes {
        match axis {
            Axis::StepsPerContact => {
                for &n in &grid.steps_per_contact {
                    add(n, DEFAULT_SKIN_D, Precision::F64);
                }
            }
            Axis::Skin => {
                for &s in &grid.skin_d {
                    add(DEFAULT_STEPS_PER_CONTACT, s, Precision::F64);
                }
            }
            Axis::Averaging => add(DEFAULT_STEPS_PER_CONTACT, DEFAULT_SKIN_D, Precision::F64),
            Axis::Precision => {
                // Beside the f64 default, so the pair is compared in one plan.
                add(DEFAULT_STEPS_PER_CONTACT, DEFAULT_SKIN_D, Precision::F64);
                add(DEFAULT_STEPS_PER_CONTACT, DEFAULT_SKIN_D, Precision::Mixed);
            }
        }
    }
    out
}

/// A sweep (in code, not from a `[sweep]` table) of `settings` on `base`, each run
/// `realisations` times (packing seeds `particles.seed` + 0, 1, …).
fn sweep_of(
    base: &Profile,
    settings: &[Setting],
    factor: f64,
    realisations: usize,
) -> Result<Sweep> {
    let text = base.to_toml_string();
    let m = &base.measure;
    let seed0 = base.particles.seed;
    let keys = vec![
        "measure.max_strain".to_string(),
        "time.skin_d".to_string(),
        "time.steps_per_contact".to_string(),
        "particles.seed".to_string(),
        "time.precision".to_string(),
    ];
    let points = settings
        .iter()
        .flat_map(|s| (0..realisations as u64).map(move |r| (s, r)))
        .enumerate()
        .map(|(index, (s, r))| {
            let max_strain = if s.reference {
                m.min_strain + factor * (m.max_strain - m.min_strain)
            } else {
                m.max_strain
            };
            // A seed past i64::MAX is written as a string of digits (the profile's rule).
            let seed = seed0.wrapping_add(r);
            let seed_toml = if seed > i64::MAX as u64 {
                format!("\"{seed}\"")
            } else {
                seed.to_string()
            };
            let overrides = vec![
                format!("{}={max_strain:?}", keys[0]),
                format!("{}={:?}", keys[1], s.skin_d),
                format!("{}={:?}", keys[2], s.steps_per_contact),
                format!("{}={seed_toml}", keys[3]),
                format!("{}=\"{}\"", keys[4], s.precision.name()),
            ];
            let profile =
                profile::parse(&text, &overrides).map_err(|e| Error::caused("tradeoff", e))?;
            let values = [
                (keys[0].clone(), serde_json::json!(max_strain)),
                (keys[1].clone(), serde_json::json!(s.skin_d)),
                (keys[2].clone(), serde_json::json!(s.steps_per_contact)),
                (keys[3].clone(), serde_json::json!(seed)),
                (keys[4].clone(), serde_json::json!(s.precision.name())),
            ]
            .into_iter()
            .collect();
            Ok(Point {
                index,
                overrides,
                values,
                profile,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Sweep {
        keys,
        base: text,
        points,
    })
}

/// A point's run ended: its state, setting and what came of it (`Ok(true)` ran now,
/// `Ok(false)` finished before, `Err` failed).
pub struct Done<'a> {
    /// The state's name.
    pub state: &'static str,
    /// The setting.
    pub setting: &'a Setting,
    /// Which realisation of it (from 0), and how many the plan runs.
    pub realisation: usize,
    /// See `realisation`.
    pub realisations: usize,
    /// Points done in all, and the plan's count.
    pub done: usize,
    /// See `done`.
    pub total: usize,
    /// What came of it.
    pub outcome: std::result::Result<bool, &'a Error>,
}

/// Run every point of `plan` not yet finished under `out`, one at a time on `threads`
/// threads (one at a time: each point's speed is measured alone). A failed point does not
/// stop the others; it is reported to `on_done` and recorded in its folder.
pub fn execute(
    plan: &TradeoffPlan,
    out: &Path,
    threads: usize,
    mut on_done: impl FnMut(&Done),
) -> Result<()> {
    let total: usize = plan.states.iter().map(|s| s.sweep.points.len()).sum();
    let mut done = 0;
    for st in &plan.states {
        let dir = st.dir(out);
        let folder = FolderPlan::of(&st.sweep, Path::new(st.name));
        folder.settle(&dir)?;
        for k in 0..st.sweep.points.len() {
            let (setting, realisation) = (&st.settings[k / st.realisations], k % st.realisations);
            let r = run_point(&folder, &st.sweep, k, &dir, Some(threads), &mut ());
            // SIGINT or SIGTERM: the running point wrote its checkpoint; a re-run with the
            // same folder continues it.
            match &r {
                Ok(Outcome::Interrupted { strain }) => {
                    return Err(Error::Interrupted(format!(
                        "{} {} at strain {strain:.3}: its checkpoint is written; run the \
                         same command again to continue",
                        st.name,
                        setting.label()
                    )))
                }
                Ok(Outcome::NotStarted) => {
                    return Err(Error::Interrupted(format!(
                        "before {} {}; run the same command again to continue",
                        st.name,
                        setting.label()
                    )))
                }
                _ => {}
            }
            done += 1;
            let outcome = match &r {
                Ok(o) => Ok(matches!(o, Outcome::Ran(_))),
                Err(e) => Err(e),
            };
            on_done(&Done {
                state: st.name,
                setting,
                realisation,
                realisations: st.realisations,
                done,
                total,
                outcome,
            });
            // An I/O failure is the folder's, not the point's: stop.
            if let Err(e) = &r {
                if e.exit_code() == crate::error::exit::IO {
                    return r.map(|_| ());
                }
            }
        }
    }
    Ok(())
}
