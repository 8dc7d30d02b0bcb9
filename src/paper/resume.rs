//! A paper run's checkpoints, so that a re-run with the same `--out` skips the state
//! points already complete and continues the others where they stopped.
//!
//! In `OUT/checkpoints/`, per point `ID`:
//! - `ID.done` (payload kind `paper-done`): the point's result and its final cell, which
//!   its children start from;
//! - `ID.ckpt` (kind `paper-point`): the point under way — its cell, run state and, for a
//!   void-ratio search, the trials so far ([`crate::shear::checkpoint`] has the format).
//!
//! Each file carries the point's key: its definition (the plan's `Point`, children left
//! out) after its ancestors' keys, so a file written for another plan (`--quick` against
//! the full one, a changed window) is not taken for this one: the point runs afresh and
//! the file is replaced. A damaged file is refused: the point fails with the error naming
//! the file, the rest goes on. The folder is removed once the whole plan has run.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::{Point, PointResult};
use crate::error::Result;
use crate::scene::shear_cell::ShearCell;
use crate::shear::checkpoint::{self, Payload, Policy};
use crate::shear::run::RunSettings;
use crate::shear::target::Search;

/// Payload kinds of the two files.
pub(super) const DONE: &str = "paper-done";
pub(super) const POINT: &str = "paper-point";

/// The folder of a paper run's checkpoints and how often a point writes one.
#[derive(Clone, Debug)]
pub struct Store {
    dir: PathBuf,
    policy: Policy,
    stop: Option<Arc<AtomicBool>>,
}

/// What a point's checkpoint holds besides the cell and the run's state: its key, the
/// point's run rules and the current trial's (strains shifted to the point's and the
/// trial's start), how it started, the search so far, and the wall time of earlier
/// sessions (s).
pub(super) type PointContext = (
    String,
    RunSettings,
    RunSettings,
    String,
    Option<Search>,
    f64,
);

/// A point as its checkpoint left it.
pub(super) type Resumed = Payload<PointContext>;

impl Store {
    /// The checkpoints of the paper run writing into `out`: `out/checkpoints`.
    pub fn in_output(out: &Path, policy: Policy) -> Self {
        Self::new(out.join("checkpoints"), policy)
    }

    /// A store in `dir` itself.
    pub fn new(dir: PathBuf, policy: Policy) -> Self {
        Self {
            dir,
            policy,
            stop: None,
        }
    }

    /// Stop the plan's points also when `flag` is set, as on
    /// [`crate::shear::checkpoint::request_stop`] (which stops every run of the process).
    pub fn stop_on(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop = Some(flag);
        self
    }

    /// True once a stop was asked for.
    pub fn stopped(&self) -> bool {
        checkpoint::stop_requested()
            || self
                .stop
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed))
    }

    pub(super) fn stop_flag(&self) -> Option<Arc<AtomicBool>> {
        self.stop.clone()
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub(super) fn policy(&self) -> Policy {
        self.policy
    }

    pub(super) fn done_path(&self, id: &str) -> PathBuf {
        self.dir.join(format!("{id}.done"))
    }

    pub(super) fn point_path(&self, id: &str) -> PathBuf {
        self.dir.join(format!("{id}.ckpt"))
    }

    /// Create the folder and remove a killed writer's temporary files.
    pub fn open(&self) -> Result<()> {
        let io =
            |e: std::io::Error| crate::error::Error::Io(format!("{}: {e}", self.dir.display()));
        std::fs::create_dir_all(&self.dir).map_err(io)?;
        for entry in std::fs::read_dir(&self.dir).map_err(io)? {
            let path = entry.map_err(io)?.path();
            let leftover = path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(crate::io::TMP_PREFIX) && n.ends_with(".tmp"));
            if leftover {
                checkpoint::remove(&path)?;
            }
        }
        Ok(())
    }

    /// Points complete and under way, as the folder holds them now.
    pub fn count(&self) -> (usize, usize) {
        let n = |ext: &str| {
            std::fs::read_dir(&self.dir).map_or(0, |d| {
                d.filter_map(|e| e.ok())
                    .filter(|e| e.path().extension().is_some_and(|x| x == ext))
                    .count()
            })
        };
        (n("done"), n("ckpt"))
    }

    /// Remove the folder (the plan has run whole).
    pub fn remove(&self) -> Result<()> {
        match std::fs::remove_dir_all(&self.dir) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(crate::error::Error::Io(
                format!("cannot remove {}: {e}", self.dir.display()),
            )),
            _ => Ok(()),
        }
    }

    /// The complete point `id` of key `key`, if its file is there and of this plan.
    pub(super) fn load_done(
        &self,
        id: &str,
        key: &str,
    ) -> Result<Option<(PointResult, ShearCell)>> {
        let path = self.done_path(id);
        if !path.exists() {
            return Ok(None);
        }
        let (k, result, cell): (String, PointResult, ShearCell) = checkpoint::read(&path, DONE)?;
        Ok((k == key).then_some((result, cell)))
    }

    /// The point `id` of key `key` under way, if its checkpoint is there and of this plan.
    pub(super) fn load_point(&self, id: &str, key: &str) -> Result<Option<Resumed>> {
        let path = self.point_path(id);
        if !path.exists() {
            return Ok(None);
        }
        let p: Resumed = checkpoint::read(&path, POINT)?;
        Ok((p.context.0 == key).then_some(p))
    }

    /// Record point `id` complete, and drop its checkpoint.
    pub(super) fn write_done(
        &self,
        id: &str,
        key: &str,
        result: &PointResult,
        cell: &ShearCell,
    ) -> Result<()> {
        let bytes = checkpoint::encode(DONE, &(key, result, cell))?;
        checkpoint::write_file(&self.done_path(id), &bytes)?;
        checkpoint::remove(&self.point_path(id))
    }
}

/// A point's key: its ancestors' keys, then its own definition without its children.
pub(super) fn key(p: &Point, parent: &str) -> String {
    let own = Point {
        children: Vec::new(),
        ..p.clone()
    };
    format!("{parent}{own:?}\n")
}
