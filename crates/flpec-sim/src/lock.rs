//! One writer per output folder: a run (or a study, a fit) holds an exclusive lock on its
//! folder's `.flpec.lock` for as long as it writes there, and a second writer is refused at
//! once, naming the folder and the process that holds it, instead of splicing its files into
//! the first one's (a `summary.json` of one run beside the `trace.csv` of another).
//!
//! The lock is the operating system's advisory file lock (`flock` on Linux, through
//! [`std::fs::File::try_lock`]): it is released when the holder exits, however it exits (a
//! crash, `kill -9`), so a stale lock never blocks a later run. The file itself stays in the
//! folder, holding the last holder's process id and command; it is never removed, because
//! removing a lock file that another process has just opened would let two writers in.

use std::io::{Read, Seek, Write};
use std::path::Path;

use crate::run::SimError;

/// The lock file's name inside an output folder.
pub const LOCK_FILE: &str = ".flpec.lock";

/// An output folder held for writing: released when dropped.
#[derive(Debug)]
pub struct OutDirLock {
    _file: std::fs::File,
}

impl OutDirLock {
    /// Create `dir` if missing and take its lock; `what` (e.g. `"flpec run closed-loop"`) is
    /// written into the lock file for the message another writer gets. A folder held by
    /// another process is [`SimError::OutDir`] naming that process; so is a folder that cannot
    /// be created or is a file.
    pub fn acquire(dir: &Path, what: &str) -> Result<OutDirLock, SimError> {
        let refuse = refusal(dir);
        make_folder(dir)?;
        let path = dir.join(LOCK_FILE);
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| refuse(format!("cannot open {LOCK_FILE}: {e}")))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.split_whitespace().collect::<Vec<_>>().join(" ");
                let holder = if holder.is_empty() {
                    "another process".to_string()
                } else {
                    holder
                };
                return Err(refuse(format!(
                    "another flpec is writing into this folder ({holder}); wait for it to \
                     finish or choose another --out"
                )));
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(refuse(format!("cannot lock {LOCK_FILE}: {e}")))
            }
        }
        // Ours now: say who holds it (best effort: the lock holds without the words).
        let _ = file
            .set_len(0)
            .and_then(|_| file.rewind())
            .and_then(|_| writeln!(file, "pid {}: {what}", std::process::id()))
            .and_then(|_| file.flush());
        Ok(OutDirLock { _file: file })
    }
}

/// The [`SimError::OutDir`] of `dir` with a reason.
pub(crate) fn refusal(dir: &Path) -> impl Fn(String) -> SimError + '_ {
    move |reason| SimError::OutDir {
        path: dir.display().to_string(),
        reason,
    }
}

/// `dir` as a folder: created if missing; a file there, or a folder that cannot be made, is
/// [`SimError::OutDir`].
pub(crate) fn make_folder(dir: &Path) -> Result<(), SimError> {
    let refuse = refusal(dir);
    if dir.exists() && !dir.is_dir() {
        return Err(refuse("exists and is not a folder".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| refuse(e.to_string()))
}

/// This process's command line, for the lock file (at most 200 characters).
pub fn this_command() -> String {
    let line = std::env::args().collect::<Vec<_>>().join(" ");
    line.chars().take(200).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_holder_is_refused_until_the_first_lets_go() {
        let dir = std::env::temp_dir().join(format!("flpec-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = OutDirLock::acquire(&dir, "flpec run closed-loop").expect("free folder");
        // A second open file description conflicts with the first even in one process.
        let e = OutDirLock::acquire(&dir, "flpec run misfire").unwrap_err();
        let m = e.to_string();
        assert!(m.contains(&dir.display().to_string()), "{m}");
        assert!(
            m.contains(&format!(
                "pid {}: flpec run closed-loop",
                std::process::id()
            )),
            "{m}"
        );
        drop(first);
        let again = OutDirLock::acquire(&dir, "flpec run misfire");
        assert!(again.is_ok(), "released on drop: {again:?}");
        drop(again);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
