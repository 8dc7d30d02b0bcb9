//! Checkpoints of a running shear cell, and the stop a signal asks for.
//!
//! A checkpoint holds the whole state of a run: the cell ([`ShearCell`]: every particle
//! column in its current order, the contact history of pairs and walls, the neighbour
//! list with its reference positions and build time, the walls, the servo and the lid,
//! the energy ledger and the last step's sums, time and step count, the configuration)
//! and the run's [`RunState`] (samples so far, the steady window, the next sampling
//! strain, the audit at the window's start), with a caller's context (`bagnold run`: the
//! resolved profile as TOML and the run rules). The neighbour list is stored, not
//! rebuilt: a rebuild at another step would reorder the particles and the pairs, and the
//! sums would change in their last bits. No random generator outlives the packing (the
//! cell's [`Rng`](crate::engine::rng::Rng) is used in its build only), so none is stored.
//! Scratch that every step writes before reading (the force passes' buffers, the contact
//! records, the lid's index list) is left out. A run continued from a checkpoint ends
//! bit for bit as the run it came from would have (`tests/checkpoint.rs`).
//!
//! The whole [`ShearCell`] is serialized by its serde derives, so a field added to it
//! later is in the checkpoint without anyone remembering to add it.
//!
//! # Format (version [`FORMAT_VERSION`])
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `BAGNOLDC` |
//! | 4 | format version, u32 little-endian |
//! | 4 | length n of the next two fields, u32 |
//! | n | `kind` (what the payload is: `run`, `paper-point`, `paper-done`), a NUL, the crate version that wrote it |
//! | 8 | payload length, u64 |
//! | 4 | CRC-32 (IEEE) of the payload, u32 |
//! | 8 | schema fingerprint of the payload, u64 ([`crate::shear::schema`]) |
//! | … | payload: postcard |
//!
//! The payload is [postcard](https://docs.rs/postcard): serde's derives give every field
//! without a hand-written layout, f64 is written as its 8 little-endian bytes (exact,
//! NaN included; JSON would round-trip only with `float_roundtrip` and not NaN at all),
//! and it is a stable, documented wire format of a maintained crate (bincode, the other
//! choice, is no longer maintained). The CRC-32 (`crc32fast`) catches every error burst
//! of up to 32 bits, so a flipped byte is always found; the length catches a truncated
//! file before the CRC is computed. A checkpoint from another format version or another
//! crate version is refused: the payload's layout is that of the structs that wrote it.
//! postcard stores no field names, so a layout changed without a version raised (fields
//! renamed, reordered, retyped to the same wire shape) would decode silently into the
//! wrong fields: the schema fingerprint, a hash of the names and kinds of the structs the
//! payload is made of, is compared with that of the value decoded, and a mismatch is
//! refused by name.
//!
//! Writes are atomic: a temporary file (`.bagnold-*.tmp`) in the same folder, written,
//! synced, renamed over the old checkpoint, and the folder synced, so the previous good
//! checkpoint stays until the new one is complete; a killed writer's temporary file is
//! removed when the result set next opens the folder.
//!
//! # Stopping on a signal
//!
//! A command that runs long calls [`watch`]; while its guard lives, a SIGINT or SIGTERM
//! handler calls [`request_stop`] instead of exiting, and each running state point stops
//! after its current step, writes its checkpoint, and returns with
//! `"stop_reason": "interrupted"`.
//!
//! # Test hooks
//!
//! For `tests/checkpoint.rs`, two environment variables make a run die at a chosen place
//! as SIGKILL would (`std::process::abort`, no destructor runs):
//! `BAGNOLD_TEST_ABORT_AT_STEP=N` after step N, `BAGNOLD_TEST_ABORT_IN_CHECKPOINT=K` in
//! the K-th checkpoint write (from 1) of the process, with half the temporary file
//! written.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scene::shear_cell::ShearCell;
use crate::shear::run::{Control, RunState};
use crate::shear::schema::fingerprint;

/// The checkpoint file of a run, in its output folder.
pub const FILE: &str = "checkpoint.bagnold";

/// The format version; raised with any change of the header or of the serialized structs
/// (2: `Simulation` keeps the contact histories its last force pass read; 3: a run's
/// `Summary`, which the paper's finished points keep, has its `validity` section and an
/// optional energy closure; 4: the schema fingerprint in the header; 5: `SimConfig` has
/// the `ledger` switch, `RunSettings` the `kinetic_stress` one; 6: `ShearCellSpec` has the
/// servo's `servo_relaxation_strain`, `Summary` the `lid_stress_deviation_rel`; 7: the
/// contact histories keep the dashpot forces, `HistoryCols::damping`, for the ledger's
/// trapezoidal booking; 8: `ShearCell` has the lid's speed-limit impulse
/// `lid_clamp_integral`, `Summary` the `lid_budget`; 9: `SimConfig` and `ShearCellSpec`
/// have the law's `precision`; 10: `ShearCellSpec`'s platforms have `frozen`, `ShearCell`
/// the `frozen_reach`, `Sample` its `contacts`; 11: `SimConfig` has `local_damping`, the
/// ledger and `StepStats` their local-damping terms; 12: `ShearCellSpec` has the servo's
/// `servo_inertia_strain`; 13: `Simulation` keeps the flow its neighbour list's rebuild test
/// was fitted to at the last build, `list_flow`).
pub const FORMAT_VERSION: u32 = 13;

const MAGIC: &[u8; 8] = b"BAGNOLDC";

/// The crate version that writes and reads checkpoints.
const CRATE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// A checkpoint that cannot be used, and why.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct CheckpointError {
    pub path: PathBuf,
    pub problem: String,
}

fn refuse(path: &Path, problem: impl Into<String>) -> Error {
    Error::caused(
        "checkpoint",
        CheckpointError {
            path: path.to_path_buf(),
            problem: problem.into(),
        },
    )
}

/// What a checkpoint holds: the caller's context, the cell and the run's state.
#[derive(Debug, Serialize, Deserialize)]
pub struct Payload<C> {
    pub context: C,
    pub cell: ShearCell,
    pub state: RunState,
}

/// [`Payload`] by reference, for writing; the same name, so the same schema fingerprint.
#[derive(Serialize)]
#[serde(rename = "Payload")]
struct PayloadRef<'a, C> {
    context: &'a C,
    cell: &'a ShearCell,
    state: &'a RunState,
}

/// The file's bytes: header and payload.
pub fn encode<T: Serialize + ?Sized>(kind: &str, payload: &T) -> Result<Vec<u8>> {
    encode_as(kind, CRATE_VERSION, payload)
}

fn encode_as<T: Serialize + ?Sized>(kind: &str, version: &str, payload: &T) -> Result<Vec<u8>> {
    let body = postcard::to_stdvec(payload)
        .map_err(|e| Error::Io(format!("cannot encode a checkpoint: {e}")))?;
    let tag = format!("{kind}\0{version}");
    let mut out = Vec::with_capacity(body.len() + 32 + tag.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(tag.len() as u32).to_le_bytes());
    out.extend_from_slice(tag.as_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
    out.extend_from_slice(&fingerprint(payload).to_le_bytes());
    out.extend_from_slice(&body);
    Ok(out)
}

/// Check the header of `bytes` (read from `path`) and decode its payload, which must be
/// of `kind`. Every refusal names the file and what is wrong with it.
pub fn decode<T: DeserializeOwned + Serialize>(path: &Path, kind: &str, bytes: &[u8]) -> Result<T> {
    let short = |what: &str| {
        refuse(
            path,
            format!("truncated: {} bytes end before its {what}", bytes.len()),
        )
    };
    let take = |at: usize, n: usize, what: &str| bytes.get(at..at + n).ok_or_else(|| short(what));
    if take(0, 8, "header")? != MAGIC {
        return Err(refuse(
            path,
            "not a bagnold checkpoint (no BAGNOLDC header)",
        ));
    }
    let u32_at = |at: usize, what: &str| -> Result<u32> {
        Ok(u32::from_le_bytes(
            take(at, 4, what)?.try_into().expect("4 bytes"),
        ))
    };
    let format = u32_at(8, "format version")?;
    if format != FORMAT_VERSION {
        return Err(refuse(
            path,
            format!(
                "checkpoint format version {format}; this bagnold ({CRATE_VERSION}) reads version \
                 {FORMAT_VERSION} only"
            ),
        ));
    }
    let n = u32_at(12, "header")? as usize;
    let tag = std::str::from_utf8(take(16, n, "header")?)
        .map_err(|_| refuse(path, "corrupt header (its kind is not text)"))?;
    let (found_kind, version) = tag
        .split_once('\0')
        .ok_or_else(|| refuse(path, "corrupt header (no crate version)"))?;
    if version != CRATE_VERSION {
        return Err(refuse(
            path,
            format!(
                "written by bagnold {version}; this is bagnold {CRATE_VERSION}, which reads only \
                 its own checkpoints"
            ),
        ));
    }
    if found_kind != kind {
        return Err(refuse(
            path,
            format!("a checkpoint of a {found_kind}, not of a {kind}"),
        ));
    }
    let at = 16 + n;
    let len = u64::from_le_bytes(take(at, 8, "payload length")?.try_into().expect("8 bytes"));
    let crc = u32_at(at + 8, "checksum")?;
    let schema = u64::from_le_bytes(
        take(at + 12, 8, "schema fingerprint")?
            .try_into()
            .expect("8 bytes"),
    );
    let body = &bytes[(at + 20).min(bytes.len())..];
    if body.len() as u64 != len {
        return Err(refuse(
            path,
            format!(
                "truncated or extended: the header says {len} payload bytes, the file holds {}",
                body.len()
            ),
        ));
    }
    let found = crc32fast::hash(body);
    if found != crc {
        return Err(refuse(
            path,
            format!("corrupt: CRC-32 of the payload is {found:08x}, the header says {crc:08x}"),
        ));
    }
    let (value, rest) = postcard::take_from_bytes(body)
        .map_err(|e| refuse(path, format!("corrupt payload: {e}")))?;
    if !rest.is_empty() {
        return Err(refuse(
            path,
            format!("corrupt payload: {} bytes left over", rest.len()),
        ));
    }
    let here = fingerprint(&value);
    if here != schema {
        return Err(refuse(
            path,
            format!(
                "written with another layout of its structs (schema fingerprint {schema:016x}, \
                 this bagnold's {here:016x}: a field renamed, reordered or retyped since, \
                 without a new format version); this bagnold cannot read it"
            ),
        ));
    }
    Ok(value)
}

/// Read the checkpoint at `path` (see [`decode`]).
pub fn read<T: DeserializeOwned + Serialize>(path: &Path, kind: &str) -> Result<T> {
    let bytes = std::fs::read(path).map_err(|e| {
        Error::Io(format!(
            "cannot read the checkpoint {}: {e}",
            path.display()
        ))
    })?;
    decode(path, kind, &bytes)
}

/// Read a run's checkpoint: its context, cell and state.
pub fn read_run<C: DeserializeOwned + Serialize>(path: &Path, kind: &str) -> Result<Payload<C>> {
    read(path, kind)
}

/// The payload kind of [`RunState::save`]'s checkpoints (an embedding program's run).
pub const RUN_STATE: &str = "run-state";

/// Write `cell` and `state` to `path` atomically, as a checkpoint of kind [`RUN_STATE`]
/// with no context (see [`RunState::save`]).
pub fn save_run(path: &Path, cell: &ShearCell, state: &mut RunState) -> Result<()> {
    state.bank_wall_time();
    let bytes = encode(
        RUN_STATE,
        &PayloadRef {
            context: &(),
            cell,
            state,
        },
    )?;
    write_file(path, &bytes)
}

/// Read a checkpoint written by [`save_run`] (see [`RunState::load`]).
pub fn load_run(path: &Path) -> Result<(ShearCell, RunState)> {
    let p: Payload<()> = read_run(path, RUN_STATE)?;
    Ok((p.cell, p.state))
}

/// Checkpoint writes by this process so far (for the test hook).
static WRITES: AtomicUsize = AtomicUsize::new(0);

/// Write `bytes` to `path` atomically (see the module doc); the previous file stays
/// until the new one is complete.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(d) => d,
        None => Path::new("."),
    };
    let io = |e: std::io::Error| Error::Io(format!("cannot write {}: {e}", path.display()));
    std::fs::create_dir_all(dir).map_err(io)?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(crate::io::TMP_PREFIX).suffix(".tmp");
    // As readable as the run's other files (tempfile's default is owner-only).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(io)?;
    let nth = WRITES.fetch_add(1, Ordering::SeqCst) + 1;
    if test_hook("BAGNOLD_TEST_ABORT_IN_CHECKPOINT") == Some(nth as u64) {
        let _ = tmp.write_all(&bytes[..bytes.len() / 2]);
        let _ = tmp.as_file().sync_all();
        std::process::abort();
    }
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    // The rename is durable only once the folder's entry is on disk.
    #[cfg(unix)]
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io)?;
    Ok(())
}

fn test_hook(name: &str) -> Option<u64> {
    std::env::var(name).ok()?.parse().ok()
}

/// When to write: every `every_steps` steps, every `every_minutes` of wall time (0: not
/// by that measure).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Policy {
    pub every_steps: u64,
    pub every_minutes: f64,
}

impl Policy {
    /// No periodic checkpoint (a stop still writes one).
    pub const ON_STOP_ONLY: Policy = Policy {
        every_steps: 0,
        every_minutes: 0.0,
    };
}

impl From<&crate::shear::profile::CheckpointSpec> for Policy {
    fn from(s: &crate::shear::profile::CheckpointSpec) -> Self {
        Policy {
            every_steps: s.every_steps,
            every_minutes: s.every_minutes,
        }
    }
}

/// The hook [`run_from`](crate::shear::run::run_from) calls after each step: writes the
/// checkpoint when it is due, and on a requested stop writes it and stops the run.
pub struct Checkpointer {
    path: PathBuf,
    kind: &'static str,
    policy: Policy,
    last: Instant,
    abort_at_step: Option<u64>,
    /// A stop flag of the caller's, besides the process-wide one.
    stop: Option<Arc<AtomicBool>>,
    /// Checkpoints written by this hook.
    pub written: usize,
}

impl Checkpointer {
    /// Checkpoints of payload `kind` to `path`, as often as `policy` says.
    pub fn new(path: PathBuf, kind: &'static str, policy: Policy) -> Self {
        Self {
            path,
            kind,
            policy,
            last: Instant::now(),
            abort_at_step: test_hook("BAGNOLD_TEST_ABORT_AT_STEP"),
            stop: None,
            written: 0,
        }
    }

    /// Stop also when `flag` is set (as on [`request_stop`], which stops every run of the
    /// process).
    pub fn stop_on(mut self, flag: Option<Arc<AtomicBool>>) -> Self {
        self.stop = flag;
        self
    }

    /// The file this hook writes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write the checkpoint of `cell` and `state`, with the caller's `context`, now.
    pub fn write<C: Serialize>(
        &mut self,
        context: &C,
        cell: &ShearCell,
        state: &mut RunState,
    ) -> Result<()> {
        cell.check_finite()?;
        state.bank_wall_time();
        let bytes = encode(
            self.kind,
            &PayloadRef {
                context,
                cell,
                state,
            },
        )?;
        write_file(&self.path, &bytes)?;
        self.last = Instant::now();
        self.written += 1;
        Ok(())
    }

    /// After a step: stop (with a checkpoint) when asked to, else write one when due.
    pub fn after_step<C: Serialize>(
        &mut self,
        context: &C,
        cell: &ShearCell,
        state: &mut RunState,
    ) -> Result<Control> {
        let steps = cell.sim.steps;
        if self.abort_at_step == Some(steps) {
            std::process::abort();
        }
        if stop_requested()
            || self
                .stop
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed))
        {
            self.write(context, cell, state)?;
            return Ok(Control::Stop);
        }
        let p = self.policy;
        let by_steps = p.every_steps > 0 && steps.is_multiple_of(p.every_steps);
        let by_time =
            p.every_minutes > 0.0 && self.last.elapsed().as_secs_f64() >= 60.0 * p.every_minutes;
        if by_steps || by_time {
            self.write(context, cell, state)?;
        }
        Ok(Control::Continue)
    }
}

/// Remove the checkpoint at `path`, if there is one (a run that finished needs none).
pub fn remove(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(Error::Io(format!("cannot remove {}: {e}", path.display())))
        }
        _ => Ok(()),
    }
}

static STOP: AtomicBool = AtomicBool::new(false);
static WATCHERS: AtomicUsize = AtomicUsize::new(0);

/// While the returned guard lives, [`request_stop`] asks the running state points to
/// stop at their next step instead of ending the process.
pub fn watch() -> Watch {
    WATCHERS.fetch_add(1, Ordering::SeqCst);
    Watch(())
}

/// See [`watch`].
pub struct Watch(());

impl Drop for Watch {
    fn drop(&mut self) {
        WATCHERS.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Ask the running state points to stop after their current step. Returns false when no
/// command watches for it (nothing would stop: the caller should end the process), or when
/// a stop was asked for already (a second signal: end the process now).
pub fn request_stop() -> bool {
    let first = !STOP.swap(true, Ordering::SeqCst);
    first && WATCHERS.load(Ordering::SeqCst) > 0
}

/// True once a stop was asked for.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_damage_to_the_file_is_named() {
        let p = Path::new("x/checkpoint.bagnold");
        let good = encode("run", &(1u32, vec![0.5f64, f64::NAN])).unwrap();
        let ok: (u32, Vec<f64>) = decode(p, "run", &good).unwrap();
        assert_eq!(ok.0, 1);
        assert!(ok.1[1].is_nan());
        let err = |bytes: &[u8], kind: &str| {
            decode::<(u32, Vec<f64>)>(p, kind, bytes)
                .unwrap_err()
                .to_string()
        };
        for cut in [0, 5, 14, good.len() - 1] {
            let e = err(&good[..cut], "run");
            assert!(
                e.contains("x/checkpoint.bagnold") && e.contains("truncated"),
                "{cut}: {e}"
            );
        }
        for at in [good.len() - 17, good.len() - 1] {
            let mut bad = good.clone();
            bad[at] ^= 0x10;
            let e = err(&bad, "run");
            assert!(e.contains("corrupt"), "{at}: {e}");
        }
        // Another format version than this build's (the version is 4 bytes LE at 8).
        let other = FORMAT_VERSION + 1;
        let mut v2 = good.clone();
        v2[8..12].copy_from_slice(&other.to_le_bytes());
        assert!(err(&v2, "run").contains(&format!("format version {other}")));
        assert!(err(&good, "paper-point").contains("a checkpoint of a run"));
        let foreign = encode_as("run", "0.0.0-other", &(1u32, vec![0.5f64])).unwrap();
        assert!(err(&foreign, "run").contains("written by bagnold 0.0.0-other"));
        assert!(err(b"{\"json\": 1}", "run").contains("not a bagnold checkpoint"));
    }

    #[derive(Serialize, Deserialize)]
    #[serde(rename = "S")]
    struct Before {
        a: f64,
        b: f64,
    }
    #[derive(Debug, Serialize, Deserialize)]
    #[serde(rename = "S")]
    struct After {
        b: f64,
        a: f64,
    }

    #[test]
    fn a_layout_of_the_same_shape_is_refused() {
        let p = Path::new("x/checkpoint.bagnold");
        let bytes = encode("run", &Before { a: 1.0, b: 2.0 }).unwrap();
        let back: Before = decode(p, "run", &bytes).unwrap();
        assert_eq!((back.a, back.b), (1.0, 2.0));
        // postcard alone reads the swapped fields back wrong, silently.
        let body = &bytes[bytes.len() - 16..];
        let wrong: After = postcard::from_bytes(body).unwrap();
        assert_eq!((wrong.a, wrong.b), (2.0, 1.0));
        let e = decode::<After>(p, "run", &bytes).unwrap_err().to_string();
        assert!(
            e.contains("x/checkpoint.bagnold") && e.contains("another layout"),
            "{e}"
        );
    }
}
