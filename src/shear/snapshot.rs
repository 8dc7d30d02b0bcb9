//! Snapshots of a running cell for ParaView: one VTK XML PolyData file per snapshot
//! (`snapshots/step-NNNNNNNNN.vtp`, N the cell's step count) and a collection,
//! `snapshots.pvd`, listing them with their simulated times, so ParaView opens the series
//! as one data set in time. The encoding is [`crate::io::vtk`]'s (base64 binary inline,
//! exact f64 bits).
//!
//! Each snapshot holds every particle, in id order (point k is particle id k in every
//! file, so a point can be followed through the series):
//! - points: positions (m), x and y wrapped into the periodic box [0, Lx) × [0, Ly) as the
//!   neighbour rebuild wraps them (between rebuilds a position may lie up to a skin
//!   outside);
//! - point data: `id`; `kind` 0 flow, 1 bottom platform, 2 top platform (the cell's
//!   groups [`FLOW`], [`BOTTOM`], [`TOP`]); `radius_m`; `velocity_m_per_s`;
//!   `angular_velocity_rad_per_s`; `force_n`, the total contact force of the last step;
//! - field data: `cell_lengths_m` (Lx, Ly, platform-to-platform height), `bottom_z_m`
//!   and `lid_z_m` (the platforms' centre planes), `time_s`, `strain`, `step`.
//!
//! Every file is written atomically into the run's [`ResultSet`] and listed in its
//! manifest; the collection is rewritten after each snapshot, so the series so far can be
//! opened while the run goes on.
//!
//! The series' bookkeeping ([`Series`]: the files so far and the next due strain and
//! step) is plain data that a run's checkpoint holds (`bagnold run`,
//! [`crate::shear::checkpoint`]): a resumed run ([`Snapshots::resume`]) counts the files
//! its earlier sessions wrote into its result set and goes on with the series, which ends
//! with the same files and the same collection as a run never interrupted.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::vtk::{pvd, DataArray, PolyData, Values};
use crate::io::ResultSet;
use crate::scene::shear_cell::{ShearCell, BOTTOM, FLOW, TOP};
use crate::shear::observe::RunObserver;

/// The folder of the snapshot files, inside the run's folder.
pub const FOLDER: &str = "snapshots";
/// The collection file, in the run's folder.
pub const COLLECTION: &str = "snapshots.pvd";

// The `kind` values the docs promise are the cell's group labels.
const _: () = assert!(FLOW == 0 && BOTTOM == 1 && TOP == 2);

/// How often a run writes a snapshot: whenever either interval, counted from the run's
/// start, comes due (an unset one never does).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Every {
    /// Every this much nominal strain.
    pub strain: Option<f64>,
    /// Every this many steps.
    pub steps: Option<u64>,
}

impl Every {
    /// Every `strain` of nominal strain.
    pub fn strain(strain: f64) -> Self {
        Self {
            strain: Some(strain),
            steps: None,
        }
    }

    /// Every `steps` steps.
    pub fn steps(steps: u64) -> Self {
        Self {
            strain: None,
            steps: Some(steps),
        }
    }
}

/// The snapshot file of step `step`, relative to the run's folder.
pub fn file_name(step: u64) -> String {
    format!("{FOLDER}/step-{step:09}.vtp")
}

/// The cell now as a point cloud (see the module doc for its arrays).
pub fn polydata(cell: &ShearCell) -> PolyData {
    let sim = &cell.sim;
    let (h, c) = (&sim.particles.hot, &sim.particles.cold);
    let n = sim.particles.len();
    // Index of particle id k in the current order.
    let mut at = vec![0usize; n];
    for (i, &id) in c.id.iter().enumerate() {
        at[id as usize] = i;
    }
    let vec3 = |col: &crate::engine::store::Vec3Cols| -> Vec<f64> {
        at.iter().flat_map(|&i| col.get(i)).collect()
    };
    let dom = &sim.domain;
    let points = at
        .iter()
        .flat_map(|&i| {
            let p = h.pos.get(i);
            [dom.wrap_coord(0, p[0]), dom.wrap_coord(1, p[1]), p[2]]
        })
        .collect();
    let scalar = |name: &str, v: f64| DataArray::new(name, 1, Values::Float64(vec![v]));
    PolyData {
        points,
        point_data: vec![
            DataArray::new(
                "id",
                1,
                Values::UInt32(at.iter().map(|&i| c.id[i]).collect()),
            ),
            DataArray::new(
                "kind",
                1,
                Values::UInt8(at.iter().map(|&i| c.group[i] as u8).collect()),
            ),
            DataArray::new(
                "radius_m",
                1,
                Values::Float64(at.iter().map(|&i| c.radius[i]).collect()),
            ),
            DataArray::new("velocity_m_per_s", 3, Values::Float64(vec3(&h.vel))),
            DataArray::new(
                "angular_velocity_rad_per_s",
                3,
                Values::Float64(vec3(&h.omega)),
            ),
            DataArray::new("force_n", 3, Values::Float64(vec3(&h.force))),
        ],
        field_data: vec![
            DataArray::new(
                "cell_lengths_m",
                3,
                Values::Float64(vec![cell.lx, cell.ly, cell.height()]),
            ),
            scalar("bottom_z_m", cell.bottom_z),
            scalar("lid_z_m", cell.lid_z),
            scalar("time_s", sim.time),
            scalar("strain", cell.strain),
            DataArray::new("step", 1, Values::Float64(vec![sim.steps as f64])),
        ],
    }
}

/// Where a snapshot series is: the intervals, where they count from, the next due
/// snapshot and the files so far (what a checkpoint keeps of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Series {
    every: Every,
    start_strain: f64,
    start_step: u64,
    /// The next snapshot by strain and by steps is the `next`-th interval after the start.
    next_strain: u64,
    next_steps: u64,
    series: Vec<(f64, String)>,
    last_step: Option<u64>,
}

impl Series {
    /// Snapshots written so far: (simulated time in s, file relative to the run's folder).
    pub fn files(&self) -> &[(f64, String)] {
        &self.series
    }

    /// A snapshot is due: the strain or step count has reached the next multiple of the
    /// interval since the start.
    pub fn due(&self, cell: &ShearCell) -> bool {
        let by_strain = self
            .every
            .strain
            .is_some_and(|e| cell.strain >= self.start_strain + self.next_strain as f64 * e);
        let by_steps = self
            .every
            .steps
            .is_some_and(|k| cell.sim.steps - self.start_step >= self.next_steps * k);
        by_strain || by_steps
    }
}

/// A run's snapshot series, written into its result set as the run goes.
pub struct Snapshots<'a> {
    results: &'a mut ResultSet,
    state: Series,
}

impl<'a> Snapshots<'a> {
    /// Start a series at the cell's present state, and write that state as its first
    /// snapshot.
    pub fn start(results: &'a mut ResultSet, every: Every, cell: &ShearCell) -> Result<Self> {
        let mut s = Self {
            results,
            state: Series {
                every,
                start_strain: cell.strain,
                start_step: cell.sim.steps,
                next_strain: 1,
                next_steps: 1,
                series: Vec::new(),
                last_step: None,
            },
        };
        s.write(cell)?;
        Ok(s)
    }

    /// Go on with a series an earlier session of the run wrote into `results`' folder, as
    /// its checkpoint kept it: its files (and the collection) are counted in the set
    /// again; one missing is an error naming it.
    pub fn resume(results: &'a mut ResultSet, state: Series) -> Result<Self> {
        for (_, name) in &state.series {
            results.record(name).map_err(|e| {
                Error::Io(format!(
                    "cannot resume the snapshot series: {e} (a snapshot the checkpoint lists)"
                ))
            })?;
        }
        if !state.series.is_empty() {
            // Rewritten from the checkpoint's list: a later session may have added files
            // the checkpoint does not hold, which are written again as the run reaches them.
            results.write(COLLECTION, pvd(&state.series).as_bytes())?;
        }
        Ok(Self { results, state })
    }

    /// The series' bookkeeping now (for a checkpoint).
    pub fn state(&self) -> &Series {
        &self.state
    }

    /// A snapshot is due (see [`Series::due`]).
    pub fn due(&self, cell: &ShearCell) -> bool {
        self.state.due(cell)
    }

    /// Write the cell now as a snapshot and the collection with it.
    pub fn write(&mut self, cell: &ShearCell) -> Result<()> {
        cell.check_finite()?;
        let st = &mut self.state;
        let step = cell.sim.steps;
        let name = file_name(step);
        self.results
            .write(&name, polydata(cell).to_vtp().as_bytes())?;
        st.series.push((cell.sim.time, name));
        self.results.write(COLLECTION, pvd(&st.series).as_bytes())?;
        st.last_step = Some(step);
        // The next multiple of each interval beyond now (a step can pass several).
        if let Some(e) = st.every.strain {
            st.next_strain = ((cell.strain - st.start_strain) / e).floor() as u64 + 1;
        }
        if let Some(k) = st.every.steps {
            st.next_steps = (step - st.start_step) / k + 1;
        }
        Ok(())
    }

    /// Snapshots written so far: (simulated time in s, file relative to the run's folder).
    pub fn series(&self) -> &[(f64, String)] {
        self.state.files()
    }

    /// End the series with the cell's final state, unless it was just written.
    pub fn finish(mut self, cell: &ShearCell) -> Result<()> {
        if self.state.last_step != Some(cell.sim.steps) {
            self.write(cell)?;
        }
        Ok(())
    }
}

impl RunObserver for Snapshots<'_> {
    fn after_step(&mut self, cell: &ShearCell) -> Result<()> {
        if self.due(cell) {
            self.write(cell)?;
        }
        Ok(())
    }
}
