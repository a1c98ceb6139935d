//! The lock on an output directory: one `swarm` process at a time writes `--out DIR`.
//! Taken before anything runs, so a second run to the same directory is refused at once
//! (naming the run that holds it) instead of computing everything and then failing or
//! replacing the first run's results. The lock is an advisory file lock (`flock`) on the
//! hidden sibling `.DIR.lock`, which the system releases when its process ends however it
//! ends, so an interrupted run never leaves a stale lock. Holding it also means no other
//! process is writing `DIR`, so the temporary `.DIR.partial-PID` directories an interrupted
//! run left behind are removed then.

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// A held lock on an output directory; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    file: File,
}

impl DirLock {
    /// Lock `dir` (absolute, normalised), creating its parent if needed, and remove the
    /// partial directories earlier interrupted runs left beside it.
    pub fn take(dir: &Path) -> Result<DirLock, String> {
        let path = sibling(dir, "lock");
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| format!("cannot write results beside `{}`: {e}", dir.display()))?;
        }
        // Another run may remove the file between our open and our lock: retry then.
        for _ in 0..8 {
            let lock = attempt(&path, dir)?;
            if let Some(lock) = lock {
                remove_stale_partials(dir);
                return Ok(lock);
            }
        }
        Err(format!(
            "cannot lock `{}`: it keeps changing",
            path.display()
        ))
    }
}

/// One try: `Some` when we hold the lock on the file that is now at `path`.
fn attempt(path: &Path, dir: &Path) -> Result<Option<DirLock>, String> {
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| format!("cannot write results beside `{}`: {e}", dir.display()))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => return Err(held(&mut file, dir)),
        Err(std::fs::TryLockError::Error(e)) => {
            return Err(format!("cannot lock `{}`: {e}", path.display()));
        }
    }
    if !same_file(&file, path) {
        return Ok(None);
    }
    let me = format!(
        "process {} (`{}`)\n",
        std::process::id(),
        std::env::args().collect::<Vec<_>>().join(" ")
    );
    file.set_len(0)
        .and_then(|_| file.write_all(me.as_bytes()))
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    Ok(Some(DirLock {
        path: path.to_path_buf(),
        file,
    }))
}

/// The refusal when another process holds the lock, naming it from what it wrote there.
fn held(file: &mut File, dir: &Path) -> String {
    let mut text = String::new();
    let _ = file.read_to_string(&mut text);
    let holder = text.lines().next().unwrap_or("").trim();
    let holder = if holder.is_empty() {
        "another swarm process".to_string()
    } else {
        holder.chars().take(300).collect()
    };
    format!(
        "`{}` is being written by another run: {holder}; wait for it to finish or choose another --out",
        dir.display()
    )
}

/// Whether the open file is still the one at `path` (not removed by the run that held it).
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Remove the file while still holding the lock, so a waiting run that opened it
        // sees (by `same_file`) that it is gone and opens a fresh one.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// `.NAME.SUFFIX` beside `dir`.
pub fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    dir.with_file_name(format!(".{name}.{suffix}"))
}

/// Remove `.NAME.partial-PID` directories beside `dir` of other processes: with the lock
/// held, no other process is writing them, so they are what interrupted runs left.
fn remove_stale_partials(dir: &Path) {
    let Some(parent) = dir.parent() else { return };
    let mine = sibling(dir, &format!("partial-{}", std::process::id()));
    let prefix = match sibling(dir, "partial-").file_name() {
        Some(p) => p.to_string_lossy().to_string(),
        None => return,
    };
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let Some(pid) = name.strip_prefix(&prefix) else {
            continue;
        };
        let stale = !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit());
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if stale && is_dir && entry.path() != mine {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}
