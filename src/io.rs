//! Result files, written atomically: a temporary file in the same folder, synced, then
//! renamed over the target (`tempfile`), so a crash or a full disk never leaves a
//! half-written result, and a failed write leaves no temporary file behind (it is
//! removed when dropped).
//!
//! A run's files form a set ([`ResultSet`]): its folder is checked before the run starts,
//! and `manifest.json`, written last, lists the files of one complete run. A folder
//! without it holds no complete result (a run was killed while writing, or is writing);
//! a file a previous run listed and this one does not write (a time series switched off)
//! is removed, so old and new results never stand side by side. A set's files may sit in
//! a subfolder of it (`snapshots/step-000000100.vtp`).
//!
//! [`vtk`] writes VTK XML PolyData and ParaView collections (a run's snapshots).

pub mod vtk;

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Write `bytes` to `path` atomically, creating its folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if path.file_name().is_none() {
        return Err(Error::Io(format!("{} is not a file path", path.display())));
    }
    let dir = match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(d) => d,
        None => Path::new("."),
    };
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::Io(format!("cannot create {}: {e}", dir.display())))?;
    let io = |e: std::io::Error| Error::Io(format!("cannot write {}: {e}", path.display()));
    let mut builder = tempfile::Builder::new();
    builder.prefix(TMP_PREFIX).suffix(".tmp");
    // A result file is as readable as any other (tempfile's default is owner-only).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// `name` is a relative path that stays inside its folder: no root, no `..`, no `.`.
fn inside(name: &str) -> bool {
    let p = Path::new(name);
    p.components().count() > 0
        && p.components()
            .all(|c| matches!(c, std::path::Component::Normal(_)))
}

/// The manifest a complete result set ends with.
pub const MANIFEST: &str = "manifest.json";

/// Temporary files of [`write_atomic`] start with this; leftovers of a killed writer are
/// removed when a result set next opens the folder.
pub(crate) const TMP_PREFIX: &str = ".bagnold-";

/// One run's result files in one folder (see the module doc).
#[derive(Debug)]
pub struct ResultSet {
    dir: std::path::PathBuf,
    /// Files the folder's previous manifest listed.
    previous: Vec<String>,
    /// (name, bytes) written by this set.
    written: Vec<(String, u64)>,
    started: bool,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Manifest {
    files: Vec<ManifestEntry>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct ManifestEntry {
    name: String,
    bytes: u64,
}

impl ResultSet {
    /// Open `dir` for a run's results before the run: create it and prove it writable
    /// (so a bad `--out` fails at once, not after the simulation). Nothing in it changes
    /// until the first [`Self::write`].
    pub fn open(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| {
            Error::Io(format!(
                "cannot create the output folder {}: {e}",
                dir.display()
            ))
        })?;
        tempfile::Builder::new()
            .prefix(TMP_PREFIX)
            .tempfile_in(dir)
            .map_err(|e| {
                Error::Io(format!(
                    "cannot write in the output folder {}: {e}",
                    dir.display()
                ))
            })?;
        let previous = std::fs::read_to_string(dir.join(MANIFEST))
            .ok()
            .and_then(|t| serde_json::from_str::<Manifest>(&t).ok())
            .map(|m| m.files.into_iter().map(|f| f.name).collect())
            .unwrap_or_default();
        Ok(Self {
            dir: dir.to_path_buf(),
            previous,
            written: Vec::new(),
            started: false,
        })
    }

    /// Write one result file (atomically); `name` is a path relative to the folder. The
    /// first write withdraws the folder's old manifest and clears a killed writer's
    /// temporary files. A file written again (a collection rewritten as it grows) is
    /// listed once, at its last size.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        if !inside(name) {
            return Err(Error::Io(format!(
                "result file {name}: not a path inside the output folder"
            )));
        }
        self.start()?;
        write_atomic(&self.dir.join(name), bytes)?;
        let size = bytes.len() as u64;
        match self.written.iter_mut().find(|(n, _)| n == name) {
            Some(entry) => entry.1 = size,
            None => self.written.push((name.to_string(), size)),
        }
        Ok(())
    }

    /// The folder the set writes into.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Count a file another writer put into the folder (atomically) as part of the set,
    /// or one an earlier session of a resumed run wrote (listed once, at its size now):
    /// `write` withdraws the old manifest first, so call it before the file is written.
    pub fn record(&mut self, name: &str) -> Result<()> {
        let p = self.dir.join(name);
        let bytes = std::fs::metadata(&p)
            .map_err(|e| Error::Io(format!("{}: {e}", p.display())))?
            .len();
        match self.written.iter_mut().find(|(n, _)| n == name) {
            Some(entry) => entry.1 = bytes,
            None => self.written.push((name.to_string(), bytes)),
        }
        Ok(())
    }

    /// Withdraw the old manifest and clear a killed writer's temporaries now (the first
    /// [`Self::write`] does it too), before files are written by other means.
    pub fn start(&mut self) -> Result<()> {
        if self.started {
            return Ok(());
        }
        let gone = |r: std::io::Result<()>| match r {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
            _ => Ok(()),
        };
        let io = |e: std::io::Error| Error::Io(format!("{}: {e}", self.dir.display()));
        gone(std::fs::remove_file(self.dir.join(MANIFEST))).map_err(io)?;
        // The folder and its subfolders one level down (a set's files sit in either).
        let mut dirs = vec![self.dir.clone()];
        for entry in std::fs::read_dir(&self.dir).map_err(io)? {
            let entry = entry.map_err(io)?;
            if entry.file_type().map_err(io)?.is_dir() {
                dirs.push(entry.path());
            }
        }
        for dir in dirs {
            for entry in std::fs::read_dir(&dir).map_err(io)? {
                let path = entry.map_err(io)?.path();
                let leftover = path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(TMP_PREFIX) && n.contains(".tmp"));
                if leftover && path.is_file() {
                    gone(std::fs::remove_file(&path)).map_err(io)?;
                }
            }
        }
        self.started = true;
        Ok(())
    }

    /// Complete the set: remove the files the previous run listed and this one did not
    /// write, then write the manifest.
    pub fn finish(mut self) -> Result<()> {
        for old in &self.previous {
            let stale = !self.written.iter().any(|(n, _)| n == old);
            // Only paths inside the folder, as ours are: never one out of it.
            if stale && inside(old) {
                let p = self.dir.join(old);
                if p.is_file() {
                    std::fs::remove_file(&p)
                        .map_err(|e| Error::Io(format!("cannot remove {}: {e}", p.display())))?;
                }
            }
        }
        let m = Manifest {
            files: std::mem::take(&mut self.written)
                .into_iter()
                .map(|(name, bytes)| ManifestEntry { name, bytes })
                .collect(),
        };
        let json = serde_json::to_string_pretty(&m).map_err(|e| Error::Io(e.to_string()))?;
        write_atomic(&self.dir.join(MANIFEST), json.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replace_whole_files_and_failures_leave_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub").join("a.txt");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&p).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o644, "{mode:o}");
        }
        // A target that is a folder cannot be replaced: an error, and no temporary left.
        let err = write_atomic(&dir.path().join("sub"), b"x").unwrap_err();
        assert!(err.to_string().contains("cannot write"), "{err}");
        let left: Vec<_> = std::fs::read_dir(dir.path().join("sub"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(left, vec!["a.txt".to_string()], "{left:?}");
    }

    #[test]
    fn a_result_set_replaces_the_previous_one_whole() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let mut first = ResultSet::open(d).unwrap();
        first.write("summary.json", b"{}").unwrap();
        first.write("timeseries.csv", b"t\n").unwrap();
        first.finish().unwrap();
        assert!(d.join(MANIFEST).is_file());
        // A killed writer's leftover, and a user's own file that no manifest lists.
        std::fs::write(d.join(".bagnold-abc.tmp"), b"x").unwrap();
        std::fs::write(d.join("notes.txt"), b"mine").unwrap();
        let mut second = ResultSet::open(d).unwrap();
        // Open changes nothing yet.
        assert!(d.join(MANIFEST).is_file() && d.join(".bagnold-abc.tmp").is_file());
        second.write("summary.json", b"{\"new\": 1}").unwrap();
        // Mid-run: no manifest, so no reader takes the folder for a complete result.
        assert!(!d.join(MANIFEST).exists());
        assert!(!d.join(".bagnold-abc.tmp").exists());
        second.finish().unwrap();
        assert!(
            !d.join("timeseries.csv").exists(),
            "the stale time series stays"
        );
        assert!(
            d.join("notes.txt").is_file(),
            "a file no manifest listed is kept"
        );
        let m: Manifest =
            serde_json::from_str(&std::fs::read_to_string(d.join(MANIFEST)).unwrap()).unwrap();
        let names: Vec<_> = m.files.iter().map(|f| (f.name.as_str(), f.bytes)).collect();
        assert_eq!(names, vec![("summary.json", 10)]);
    }

    #[test]
    fn files_in_a_subfolder_belong_to_the_set_and_leave_with_it() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let mut first = ResultSet::open(d).unwrap();
        first.write("snapshots/step-1.vtp", b"one").unwrap();
        first.write("snapshots.pvd", b"<a/>").unwrap();
        first.write("snapshots.pvd", b"<a/><b/>").unwrap();
        first.finish().unwrap();
        let m: Manifest =
            serde_json::from_str(&std::fs::read_to_string(d.join(MANIFEST)).unwrap()).unwrap();
        let names: Vec<_> = m.files.iter().map(|f| (f.name.as_str(), f.bytes)).collect();
        assert_eq!(
            names,
            vec![("snapshots/step-1.vtp", 3), ("snapshots.pvd", 8)],
            "a rewritten file is listed once, at its last size"
        );
        std::fs::write(d.join("snapshots/.bagnold-x.tmp"), b"x").unwrap();
        let mut second = ResultSet::open(d).unwrap();
        second.write("summary.json", b"{}").unwrap();
        assert!(!d.join("snapshots/.bagnold-x.tmp").exists());
        second.finish().unwrap();
        assert!(
            !d.join("snapshots/step-1.vtp").exists(),
            "stale snapshot kept"
        );
        for bad in ["../x", "/tmp/x", "a/../../x", "./x", ""] {
            let mut s = ResultSet::open(d).unwrap();
            assert!(s.write(bad, b"x").is_err(), "{bad}");
        }
    }

    #[test]
    fn an_output_folder_that_cannot_be_written_fails_at_open() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a-file");
        std::fs::write(&file, b"x").unwrap();
        let err = ResultSet::open(&file.join("out")).unwrap_err();
        assert!(err.to_string().contains("output folder"), "{err}");
    }
}
