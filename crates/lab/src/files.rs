//! Output files written atomically: each goes to a temporary file beside
//! its destination and is moved into place only when whole, so a failed or
//! interrupted run leaves earlier results as they were and no partial file.
//!
//! - [`Output`]: one file; [`Output::create`] checks the destination and
//!   makes the temporary file before any work, [`Output::commit`] moves it
//!   into place.
//! - [`commit_all`]: several outputs of one command, moved into place only
//!   once every one is written.
//! - [`abandon_all`]: removes every temporary file still being written and
//!   keeps any more from being moved into place (for a Ctrl-C handler, just
//!   before the process exits).

use crate::store::StoreError;
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Temporary files being written, by path.
static PENDING: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

fn pending() -> MutexGuard<'static, BTreeSet<PathBuf>> {
    PENDING.lock().unwrap_or_else(|p| p.into_inner())
}

/// A file being written next to its destination.
pub struct Output {
    /// Taken by `commit`.
    file: Option<std::io::BufWriter<tempfile::NamedTempFile>>,
    temp: PathBuf,
    path: PathBuf,
}

impl Output {
    /// Checks that `path` can be written (its folder exists, it is not a
    /// folder itself) and makes the temporary file beside it.
    pub fn create(path: &Path) -> Result<Output, StoreError> {
        let dir = parent(path);
        let refuse = |why: String| StoreError::Refused(path.to_path_buf(), why);
        if !dir.is_dir() {
            return Err(refuse(format!(
                "the folder {} does not exist",
                dir.display()
            )));
        }
        if path.is_dir() {
            return Err(refuse("is a folder; give a file name".into()));
        }
        if path.file_name().is_none() {
            return Err(refuse("not a file name".into()));
        }
        let mut builder = tempfile::Builder::new();
        // The destination's extension too, for writers that go by it.
        let suffix = path
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        builder.prefix(".tmp-").suffix(&suffix);
        // tempfile's default, 0600, would surprise whoever shares the results.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let mut registry = pending();
        let tmp = builder
            .tempfile_in(dir)
            .map_err(|e| refuse(format!("cannot create a file in {}: {e}", dir.display())))?;
        let temp = tmp.path().to_path_buf();
        registry.insert(temp.clone());
        Ok(Output {
            file: Some(std::io::BufWriter::new(tmp)),
            temp,
            path: path.to_path_buf(),
        })
    }

    /// Where the file will go.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file, for writers that take a path (it is replaced
    /// by whatever they write there).
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    pub fn writer(&mut self) -> &mut impl Write {
        self.file.as_mut().expect("not yet committed")
    }

    /// Writes `bytes` (after anything written before).
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), StoreError> {
        self.writer()
            .write_all(bytes)
            .map_err(|e| StoreError::Io(self.path.clone(), e))
    }

    /// Flushes the file to disk and moves it into place.
    pub fn commit(mut self) -> Result<(), StoreError> {
        let path = self.path.clone();
        let io = |e| StoreError::Io(path.clone(), e);
        let file = self.file.take().expect("not yet committed");
        let tmp = file.into_inner().map_err(|e| io(e.into_error()))?;
        // By its path: a writer given the path may have replaced the file.
        std::fs::File::open(&self.temp)
            .and_then(|f| f.sync_all())
            .map_err(io)?;
        let mut registry = pending();
        if !registry.remove(&self.temp) {
            // Abandoned: the process is exiting.
            return Err(io(std::io::Error::other("interrupted")));
        }
        tmp.into_temp_path()
            .persist(&path)
            .map_err(|e| io(e.error))?;
        drop(registry);
        Ok(())
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // The temporary file removes itself; it is no longer pending.
        pending().remove(&self.temp);
    }
}

/// Checks that no two outputs name the same file.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> Result<(), StoreError> {
    let id = |p: &Path| {
        let dir = std::fs::canonicalize(parent(p)).unwrap_or_else(|_| parent(p).to_path_buf());
        dir.join(p.file_name().unwrap_or_default())
    };
    for (i, (a, pa)) in outputs.iter().enumerate() {
        for (b, pb) in &outputs[..i] {
            if id(pa) == id(pb) {
                return Err(StoreError::Refused(
                    pa.to_path_buf(),
                    format!("{b} and {a} name the same file"),
                ));
            }
        }
    }
    Ok(())
}

/// Moves every output into place, once all are written.
pub fn commit_all(outputs: Vec<Output>) -> Result<(), StoreError> {
    for o in outputs {
        o.commit()?;
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically, creating its folder if need be.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    std::fs::create_dir_all(parent(path)).map_err(|e| StoreError::Io(path.to_path_buf(), e))?;
    let mut out = Output::create(path)?;
    out.write(bytes)?;
    out.commit()
}

/// Removes every temporary file still being written (and any sibling a
/// writer given its path made from its name, such as `srmr-draw`'s
/// `.NAME.PID.part.png`), and returns a guard that keeps any more from
/// being moved into place while it lives: hold it until the process exits.
pub fn abandon_all() -> MutexGuard<'static, BTreeSet<PathBuf>> {
    let mut registry = pending();
    for temp in std::mem::take(&mut *registry) {
        let _ = std::fs::remove_file(&temp);
        let (Some(name), Ok(entries)) = (temp.file_name(), std::fs::read_dir(parent(&temp))) else {
            continue;
        };
        let prefix = format!(".{}.", name.to_string_lossy());
        for entry in entries.flatten() {
            if entry.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
    registry
}

fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_reaches_the_destination_until_commit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, "old").unwrap();
        let mut out = Output::create(&path).unwrap();
        out.write(b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        drop(out);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let mut out = Output::create(&path).unwrap();
        out.write(b"new").unwrap();
        out.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn refuses_folders_missing_folders_and_the_same_file_twice() {
        let dir = tempfile::tempdir().unwrap();
        assert!(Output::create(dir.path()).is_err());
        assert!(Output::create(&dir.path().join("no/such/file")).is_err());
        let a = dir.path().join("a");
        let same = dir.path().join(".").join("a");
        assert!(check_distinct(&[("--out", &a), ("--curve", &same)]).is_err());
        assert!(check_distinct(&[("--out", &a), ("--curve", &dir.path().join("b"))]).is_ok());
    }
}
