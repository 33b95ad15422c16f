//! One run per output folder: the lock file `OUT/.compare.lock`, holding
//! the holder's pid, host and start time, taken by every run and resume
//! and released on every exit path; a stale lock (its process gone) is
//! taken over with a warning (docs/checkpoints.md, "One run per folder").

use super::{
    create_dir, forget, registry, remove_temporaries_of, temporary_path, write_atomic, HELD,
};
use crate::error::CompareError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The lock file of an output folder ([`OutputLock`]).
pub const LOCK_NAME: &str = ".compare.lock";

/// Who holds a lock: what its file says.
#[derive(Debug, Clone, PartialEq)]
struct Holder {
    pid: u32,
    host: String,
    /// The process's start time (clock ticks after boot, Linux
    /// `/proc/PID/stat` field 22), which tells a reused pid; `None` where
    /// unknown.
    start: Option<u64>,
}

impl Holder {
    fn me() -> Self {
        let pid = std::process::id();
        Self {
            pid,
            host: host_name(),
            start: start_time(pid),
        }
    }

    fn to_text(&self) -> String {
        let mut s = format!("pid = {}\nhost = \"{}\"\n", self.pid, self.host);
        if let Some(t) = self.start {
            s.push_str(&format!("start = {t}\n"));
        }
        s
    }

    fn parse(text: &str) -> Option<Self> {
        let mut pid = None;
        let mut host = None;
        let mut start = None;
        for line in text.lines() {
            let (k, v) = line.split_once(" = ")?;
            match k {
                "pid" => pid = Some(v.parse().ok()?),
                "host" => host = Some(v.strip_prefix('"')?.strip_suffix('"')?.to_string()),
                "start" => start = Some(v.parse().ok()?),
                _ => return None,
            }
        }
        Some(Self {
            pid: pid?,
            host: host?,
            start,
        })
    }

    /// Whether the holder still runs: `Some(false)` if it is known to
    /// have ended (same host, and no process with its pid, or one that
    /// started at another time, or a zombie), `None` if that cannot be
    /// told (another host, or no `/proc`).
    fn alive(&self) -> Option<bool> {
        if self.host != host_name() || !Path::new("/proc/self/stat").exists() {
            return None;
        }
        let Some((state, start)) = proc_stat(self.pid) else {
            return Some(false);
        };
        Some(state != 'Z' && self.start.is_none_or(|t| t == start))
    }

    fn describe(&self) -> String {
        format!("compare process {} on host {}", self.pid, self.host)
    }
}

/// This machine's name (Linux `/proc/sys/kernel/hostname`, else
/// `/etc/hostname`, else `HOSTNAME`, else `unknown`).
fn host_name() -> String {
    ["/proc/sys/kernel/hostname", "/etc/hostname"]
        .iter()
        .find_map(|f| std::fs::read_to_string(f).ok())
        .map(|s| s.trim().to_string())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .filter(|s| !s.is_empty() && !s.contains(['"', '\n']))
        .unwrap_or_else(|| "unknown".into())
}

/// The state letter and start time of process `pid` from
/// `/proc/PID/stat` (`None`: no such process, or no `/proc`).
fn proc_stat(pid: u32) -> Option<(char, u64)> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // "PID (COMM) STATE ..." where COMM may hold spaces and parentheses:
    // the fields after the last ')' are 3 (state) to 52; 22 is the start.
    let rest = &text[text.rfind(')')? + 1..];
    let mut f = rest.split_whitespace();
    let state = f.next()?.chars().next()?;
    let start = f.nth(18)?.parse().ok()?;
    Some((state, start))
}

fn start_time(pid: u32) -> Option<u64> {
    proc_stat(pid).map(|(_, t)| t)
}

/// One run per output folder: the file [`LOCK_NAME`] in the folder,
/// holding the pid, host and start time of the process that writes into
/// it, while that process runs. Dropping it (every way a run ends but a
/// kill: success, error, unwinding; [`exit_abandoning`] for an immediate exit)
/// removes the file, so a finished run leaves none among its outputs.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
}

impl OutputLock {
    /// Takes the lock of the folder `dir` (created if missing). A lock held
    /// by a process that still runs, or whose state cannot be told (on
    /// another host), refuses with [`CompareError::Busy`] naming the
    /// holder; one whose process has ended (killed, crashed) is stale: it
    /// is taken over with a one-line warning on stderr, and the temporary
    /// files that process left in `dir` and in its subfolders are removed
    /// ([`remove_temporaries_of`]). The lock file is created complete
    /// (written beside it, then hard-linked to its name, which fails if
    /// the name exists), so another process never reads half a lock.
    pub fn acquire(dir: &Path) -> Result<Self, CompareError> {
        create_dir(dir)?;
        let path = dir.join(LOCK_NAME);
        let me = Holder::me();
        for _ in 0..3 {
            if Self::create(&path, &me)? {
                registry(&HELD).push(path.clone());
                return Ok(Self { path });
            }
            let text = match std::fs::read_to_string(&path) {
                Ok(t) => t,
                // Released between our attempt and the read: try again.
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(CompareError::io(&path, e)),
            };
            let busy = |message: String| CompareError::Busy {
                dir: dir.to_path_buf(),
                message,
            };
            let Some(holder) = Holder::parse(&text) else {
                return Err(busy(format!(
                    "its lock {} is not one compare writes; remove it if no compare run uses this folder",
                    path.display()
                )));
            };
            match holder.alive() {
                Some(true) => {
                    return Err(busy(format!(
                        "{} is writing into it (lock {}); wait for it to end, or choose another output folder",
                        holder.describe(),
                        path.display()
                    )))
                }
                None => {
                    return Err(busy(format!(
                        "it is locked by {} (lock {}), which cannot be checked from here; remove the lock if that run has ended, or choose another output folder",
                        holder.describe(),
                        path.display()
                    )))
                }
                Some(false) => {}
            }
            // Stale. Remove it only if it is still the one judged stale
            // (not a lock another process has just taken over).
            if std::fs::read_to_string(&path).ok().as_deref() == Some(text.as_str()) {
                match std::fs::remove_file(&path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(CompareError::io(&path, e))
                    }
                    _ => {}
                }
            }
            eprintln!(
                "warning: {} took over the lock {} of {}, which has ended (killed or crashed)",
                dir.display(),
                path.display(),
                holder.describe()
            );
            remove_temporaries_of(dir, holder.pid)?;
            let subdirs = std::fs::read_dir(dir).map_err(|e| CompareError::io(dir, e))?;
            for e in subdirs.flatten() {
                if e.file_type().is_ok_and(|t| t.is_dir()) {
                    remove_temporaries_of(&e.path(), holder.pid)?;
                }
            }
        }
        Err(CompareError::Busy {
            dir: dir.to_path_buf(),
            message: format!(
                "its lock {} keeps changing hands; another compare run is starting in it",
                path.display()
            ),
        })
    }

    /// Creates the lock file for `me` if there is none; false if there is.
    fn create(path: &Path, me: &Holder) -> Result<bool, CompareError> {
        let tmp = temporary_path(path);
        write_atomic(&tmp, me.to_text().as_bytes())?;
        let r = std::fs::hard_link(&tmp, path);
        let _ = std::fs::remove_file(&tmp);
        match r {
            Ok(()) => Ok(true),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
            // A file system without hard links: create the name, then
            // fill it (a reader may then briefly find it empty, and
            // refuses the folder).
            Err(_) => match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(path)
            {
                Ok(mut f) => f
                    .write_all(me.to_text().as_bytes())
                    .and_then(|()| f.sync_all())
                    .map(|()| true)
                    .map_err(|e| CompareError::io(path, e)),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
                Err(e) => Err(CompareError::io(path, e)),
            },
        }
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        forget(&HELD, &self.path);
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::tests::DEAD_PID;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_lock_refuses_a_second_holder_and_goes_with_its_holder() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let lock = OutputLock::acquire(&out).unwrap();
        let text = std::fs::read_to_string(out.join(LOCK_NAME)).unwrap();
        assert_eq!(Holder::parse(&text), Some(Holder::me()), "{text}");
        assert!(text.starts_with(&format!("pid = {}\n", std::process::id())));
        // The holder runs (it is this process): a second run is refused.
        let e = OutputLock::acquire(&out).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!(
                "output folder {} is busy: compare process {}",
                out.display(),
                std::process::id()
            )),
            "{msg}"
        );
        assert!(!msg.contains('\n'), "{msg}");
        drop(lock);
        assert!(names(&out).is_empty(), "{:?}", names(&out));
        drop(OutputLock::acquire(&out).unwrap());
        assert!(names(&out).is_empty());
    }

    #[test]
    fn a_stale_lock_is_taken_over_with_its_temporaries_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        std::fs::create_dir(out.join("vtk")).unwrap();
        let dead = Holder {
            pid: DEAD_PID,
            ..Holder::me()
        };
        std::fs::write(out.join(LOCK_NAME), dead.to_text()).unwrap();
        let left = format!(".compare-{DEAD_PID}-9.disks_000003.vtp.tmp");
        std::fs::write(out.join("vtk").join(&left), "half").unwrap();
        std::fs::write(
            out.join(format!(".compare-{DEAD_PID}-8.energy.csv.tmp")),
            "half",
        )
        .unwrap();
        std::fs::write(out.join("notes.tmp"), "mine").unwrap();
        let lock = OutputLock::acquire(out).unwrap();
        assert_eq!(names(out), vec![LOCK_NAME, "notes.tmp", "vtk"]);
        assert!(names(&out.join("vtk")).is_empty());
        drop(lock);
        // A pid reused by a process that started at another time: stale.
        let reused = Holder {
            start: Holder::me().start.map(|t| t + 1),
            ..Holder::me()
        };
        if reused.start.is_some() {
            std::fs::write(out.join(LOCK_NAME), reused.to_text()).unwrap();
            drop(OutputLock::acquire(out).unwrap());
        }
        // Another host's holder cannot be checked: refused.
        let remote = Holder {
            host: "elsewhere".into(),
            ..Holder::me()
        };
        std::fs::write(out.join(LOCK_NAME), remote.to_text()).unwrap();
        let e = OutputLock::acquire(out).unwrap_err().to_string();
        assert!(e.contains("on host elsewhere"), "{e}");
        assert!(e.contains("cannot be checked"), "{e}");
        // A file that is not a lock of compare: refused, left as it is.
        std::fs::write(out.join(LOCK_NAME), "whatever").unwrap();
        let e = OutputLock::acquire(out).unwrap_err().to_string();
        assert!(e.contains("is not one compare writes"), "{e}");
        assert_eq!(std::fs::read(out.join(LOCK_NAME)).unwrap(), b"whatever");
    }
}
