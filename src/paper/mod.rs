//! The seed paper's experiments as one plan (`bagnold paper`): Tables 2 and 3, Figures 3,
//! 4 and 5, and the cell-size check, each state point a steady shear-cell run.
//!
//! The plan is a tree of state points. A root starts from a fresh packing (a built-in
//! profile of `profiles/`, with overrides); a child continues from its parent's final
//! state, changed in one of two ways:
//! - a new diameter: the state rescaled in d ([`ShearCell::rescaled`](crate::scene::shear_cell::ShearCell::rescaled)), which the
//!   dynamics do not see (the paper's collapse, Tables 2 and 3) — the quick plan's 1 cm
//!   and 1 mm rows;
//! - a new target stress with V scaled by √(σ/σ_parent), Bagnold's scaling (σ ∝ ρ d² γ̇²
//!   for rigid grains) — used for dense states only, which settle in a few strain. A
//!   loose state continued at another stress first dilates and then compacts for
//!   ≈ 200 strain, as slowly as a fresh packing (measured: e = 1.45 sixty strain after a
//!   step from 25 to 8.7 kPa), so loose points are roots of their own.
//!
//! A point with a target void ratio is searched for with [`target_void_ratio`](crate::shear::target::target_void_ratio). Children
//! run in parallel on the rayon pool; each point's result depends only on its path from
//! the root, so the report is the same on any number of threads.
//!
//! `quick` trims the plan: the 1 cm and 1 mm rows rescaled from the 4 cm state, shorter
//! windows, five Figure 4 points, one trial per state point (its e is reported against
//! the target, within ±0.02 counted as converged).
//!
//! The files, by job:
//! - [`plan`](mod@plan): the plan, one builder per experiment, and its pruning;
//! - [`execute`](mod@execute): running the points on the rayon pool, failures included;
//! - [`resume`]: the checkpoints that let a re-run skip complete points and continue the others;
//! - [`outputs`]: `results.json` read back, and every output written;
//! - [`published`]: the paper's own numbers, each with where in the paper it is;
//! - [`analysis`]: the Figure 4 and 5 numbers and the points of each table and figure;
//! - [`csv`] and [`markdown`]: the CSV files and `report.md`;
//! - [`figures`]: the fits and the Eq. 4–5 transform; [`charts`]: the PNG and SVG charts.

pub mod analysis;
#[cfg(feature = "charts")]
pub mod charts;
pub mod csv;
pub mod execute;
pub mod figures;
pub mod loose;
pub mod markdown;
pub mod outputs;
pub mod peers;
pub mod plan;
pub mod published;
pub mod resume;

use serde::{Deserialize, Serialize};

use crate::shear::run::{RunSettings, Summary};

pub use execute::{execute, execute_observed, execute_with};
pub use outputs::{load_results, write_outputs, Saved};
pub use plan::{cell_side_d, count, figure4_stresses, is_figure4, plan, prune, window};
pub use published::{E_DENSE, E_LOOSE, E_LOOSE_T2};
pub use resume::Store;

/// Which table or figure a point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Group {
    /// Table 2, rows A–C (950 Pa, e ≈ 1.18).
    Table2Loose,
    /// Table 2, rows E–G (950 Pa, e ≈ 0.826).
    Table2Dense,
    /// Table 3, rows A–C (25 kPa, e ≈ 1.175).
    Table3,
    /// Figure 4: 4 cm particles at e ≈ 1.175 from 1 to 75 kPa.
    Figure4,
    /// Figure 3: 1 mm particles at the paper's four void ratios.
    Figure3,
    /// The same state point in the 912-, 641- and 552-particle cells.
    CellSize,
}

/// How a point's shear velocity is chosen.
#[derive(Clone, Copy, Debug)]
pub enum Velocity {
    /// The starting profile's V (roots) or the parent's (children).
    Inherit,
    /// V_parent √(σ / σ_parent): Bagnold's collisional scaling.
    Bagnold,
}

/// Where a point starts.
#[derive(Clone, Debug)]
pub enum Start {
    /// A fresh packing from a built-in profile, with `key=value` overrides.
    Fresh {
        profile: &'static str,
        overrides: Vec<String>,
    },
    /// The parent's final state, with the changes of the point.
    Continue,
}

/// One state point of the plan.
#[derive(Clone, Debug)]
pub struct Point {
    pub id: String,
    pub group: Group,
    pub start: Start,
    pub d_m: Option<f64>,
    pub sigma_n_pa: Option<f64>,
    pub velocity: Velocity,
    /// Target void ratio and tolerance, with the most trials allowed.
    pub target: Option<(f64, f64, usize)>,
    /// Run rules; strains are counted from the point's start.
    pub run: RunSettings,
    /// Run rules of target trials after the first (strains from each trial's start).
    pub retrial: RunSettings,
    pub children: Vec<Point>,
}

/// A point's measured result.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PointResult {
    pub id: String,
    pub group: Group,
    /// `"fresh packing (profile)"` or `"from <parent>"`: how the point started.
    pub origin: String,
    pub d_m: f64,
    pub particles: usize,
    pub target_void_ratio: Option<f64>,
    pub trials: usize,
    pub converged: Option<bool>,
    /// (V m/s, e) of each trial of a targeted point.
    #[serde(default)]
    pub trial_path: Vec<(f64, f64)>,
    pub summary: Summary,
    pub wall_s: f64,
    /// The point's profiles across the gap over its steady window (`null` in results
    /// written before the profiles existed).
    #[serde(default)]
    pub profiles: Option<crate::measure::profiles::Profiles>,
}

/// A point that could not be run (and the points that continue from it, skipped).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Failure {
    pub id: String,
    pub message: String,
    pub skipped: Vec<String>,
}

/// What a plan produced.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Outcome {
    pub results: Vec<PointResult>,
    pub failures: Vec<Failure>,
}
