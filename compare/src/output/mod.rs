//! Output files of a run: one atomic writer that every file goes through,
//! CSV tables that carry the run's parameters, and the parameter file
//! beside them.
//!
//! Atomic writes ([`write_atomic_with`]): a file is written into a
//! temporary file in the same folder (`NAME.tmp`), flushed and synced to
//! disk, then renamed over `NAME`. A rename within one folder replaces the
//! directory entry in one step (POSIX `rename(2)`), so a reader, or a run
//! that crashed, sees the old file, the complete new file, or nothing:
//! never half a file. A write that fails midway removes its temporary file.
//! Every file the `compare` command writes (CSV, TOML, PNG, VTK, XYZ,
//! summaries, checkpoints) goes through it.
//!
//! CSV convention (documented in `docs/pipe-fall.md` and
//! `docs/output-formats.md`): every output folder has a `params.toml`
//! holding every parameter of the run, the seed included, and ending with
//! the `[provenance]` table ([`provenance`]); every CSV file starts with
//! the same TOML document as comment lines, each prefixed by `# `,
//! followed by one header row and the data rows. A CSV therefore stands on
//! its own: strip the `# ` lines to get the parameters back ([`read_csv`]
//! does), and any CSV reader that skips `#` comments (the `csv` crate with
//! `comment(Some(b'#'))`, pandas with `comment='#'`) reads the table.
//! Column names carry their units ([`provenance::unit_suffix`]). A
//! [`CsvOut`] keeps its rows in memory and writes the whole file
//! atomically whenever it is saved (at a checkpoint, and when it is
//! finished), so a CSV on disk is always a complete table of the rows up
//! to some sample.

use crate::error::CompareError;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

mod lock;
pub mod provenance;

/// The prefix of the temporary files of the process `pid`:
/// `.compare-PID-`.
fn temporary_prefix(pid: u32) -> String {
    format!(".compare-{pid}-")
}

/// The temporary file a write of `path` goes through, in the same folder
/// (a rename never crosses file systems): `.compare-PID-K.NAME.tmp`, with
/// this process's id `PID` and a number `K` counted up by the process, so
/// that no two writes, of one process or of two, share a temporary, and
/// the temporaries a killed process left are told by its id
/// ([`OutputLock::acquire`] removes them).
pub fn temporary_path(path: &Path) -> PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let k = NEXT.fetch_add(1, Ordering::Relaxed);
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    path.with_file_name(format!(
        "{}{k}.{name}.tmp",
        temporary_prefix(std::process::id())
    ))
}

/// The temporary files being written now and the locks held, by this
/// process: what [`exit_abandoning`] removes when the process must end at once.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static HELD: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn registry(m: &Mutex<Vec<PathBuf>>) -> std::sync::MutexGuard<'_, Vec<PathBuf>> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn forget(m: &Mutex<Vec<PathBuf>>, path: &Path) {
    let mut v = registry(m);
    if let Some(k) = v.iter().position(|p| p == path) {
        v.swap_remove(k);
    }
}

/// Ends the process at once with status `code`, after removing the
/// temporary files it is writing and the output locks it holds: for a
/// process that must end without unwinding (a second Ctrl-C), so that it
/// leaves neither behind. The registry of temporaries stays locked until
/// the end, so no other thread creates one in between.
pub fn exit_abandoning(code: i32) -> ! {
    let mut tmp = registry(&IN_FLIGHT);
    for p in tmp.drain(..) {
        let _ = std::fs::remove_file(p);
    }
    for p in registry(&HELD).drain(..) {
        let _ = std::fs::remove_file(p);
    }
    std::process::exit(code)
}

/// Writes `path` atomically with what `write` puts into the writer it is
/// given: a buffered temporary file ([`temporary_path`]), flushed and
/// synced, then renamed over `path`. If `write` (or any step) fails, the
/// temporary file is removed, `path` is left as it was (absent or the
/// previous complete version) and the error names the file.
pub fn write_atomic_with<F>(path: &Path, write: F) -> Result<(), CompareError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let tmp = temporary_path(path);
    // Created and registered in one step ([`exit_abandoning`]).
    let file = {
        let mut in_flight = registry(&IN_FLIGHT);
        let file = std::fs::File::create(&tmp).map_err(|e| CompareError::io(&tmp, e))?;
        in_flight.push(tmp.clone());
        file
    };
    let r = write_through(path, &tmp, file, write);
    forget(&IN_FLIGHT, &tmp);
    r
}

fn write_through<F>(
    path: &Path,
    tmp: &Path,
    file: std::fs::File,
    write: F,
) -> Result<(), CompareError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let fill = || -> std::io::Result<()> {
        let mut buf = BufWriter::new(file);
        write(&mut buf)?;
        let file = buf.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()
    };
    if let Err(e) = fill() {
        let _ = std::fs::remove_file(tmp);
        return Err(CompareError::io(path, e));
    }
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        CompareError::io(path, e)
    })
}

/// Removes the temporary files ([`temporary_path`]) that the process `pid`
/// left in `dir` (it was killed while writing); returns how many. Only
/// names of the form `.compare-PID-K.NAME.tmp` with that `PID` and a
/// number `K` go: every other file, a user's `notes.tmp` or the
/// temporaries of another process, is left alone. A missing folder has
/// none.
pub fn remove_temporaries_of(dir: &Path, pid: u32) -> Result<usize, CompareError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(CompareError::io(dir, e)),
    };
    let prefix = temporary_prefix(pid);
    let mut n = 0;
    for e in entries {
        let e = e.map_err(|e| CompareError::io(dir, e))?;
        let name = e.file_name();
        let Some(rest) = name.to_str().and_then(|s| s.strip_prefix(&prefix)) else {
            continue;
        };
        let (k, tail) = rest.split_once('.').unwrap_or(("", ""));
        let ours = !k.is_empty()
            && k.bytes().all(|b| b.is_ascii_digit())
            && tail.len() > ".tmp".len()
            && tail.ends_with(".tmp");
        let path = e.path();
        if ours && path.is_file() {
            std::fs::remove_file(&path).map_err(|e| CompareError::io(&path, e))?;
            n += 1;
        }
    }
    Ok(n)
}

pub use lock::{OutputLock, LOCK_NAME};

/// Writes `bytes` to `path` atomically ([`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CompareError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Columns of the tables a pipe-fall checkpoint carries whose name there
/// is the one of output schema 0 (before the units, docs/checkpoints.md):
/// `(file, name in the checkpoint, name in the file)`. A [`CsvOut`] keeps
/// a table in memory, and so in a checkpoint, under the first name and
/// writes the second; so the checkpoint's bytes stay those of its format,
/// and a checkpoint written before the renaming resumes into files with
/// the new names.
pub const CHECKPOINT_NAMES: [(&str, &str, &str); 9] = [
    ("centre.csv", "y_cm_mm", "y_com_mm"),
    ("centre.csv", "vy_cm", "vy_com_m_s"),
    ("centre.csv", "vy_free", "vy_free_m_s"),
    ("centre.csv", "vy_wall", "vy_wall_m_s"),
    ("centre.csv", "vy_centre", "vy_centre_m_s"),
    ("velocity.csv", "vy", "vy_m_s"),
    ("snapshots.csv", "vx", "vx_m_s"),
    ("snapshots.csv", "vy", "vy_m_s"),
    ("snapshots.csv", "spin", "spin_rad_s"),
];

/// The name the column `name` of the file `file` has in memory and in a
/// checkpoint ([`CHECKPOINT_NAMES`]).
fn stored_name<'a>(file: &str, name: &'a str) -> &'a str {
    CHECKPOINT_NAMES
        .iter()
        .find(|(f, _, new)| *f == file && *new == name)
        .map_or(name, |(_, old, _)| old)
}

/// The name the column kept as `name` of the table `file` has in the
/// file ([`CHECKPOINT_NAMES`]).
fn file_name_of<'a>(file: &str, name: &'a str) -> &'a str {
    CHECKPOINT_NAMES
        .iter()
        .find(|(f, old, _)| *f == file && *old == name)
        .map_or(name, |(_, _, new)| new)
}

/// A CSV file being written: the parameter comment lines, the header and
/// the rows so far, kept in memory and written atomically by
/// [`CsvOut::save`] and [`CsvOut::finish`].
pub struct CsvOut {
    path: PathBuf,
    writer: csv::Writer<Vec<u8>>,
}

impl CsvOut {
    /// A table for `dir/name` that starts with `params` (a TOML document)
    /// as `# ` comment lines and the header row. Nothing is written to disk
    /// until [`CsvOut::save`] or [`CsvOut::finish`].
    pub fn create(
        dir: &Path,
        name: &str,
        params: &str,
        header: &[&str],
    ) -> Result<Self, CompareError> {
        let path = dir.join(name);
        let mut buf = Vec::new();
        for line in params.lines() {
            writeln!(buf, "# {line}").map_err(|e| CompareError::io(&path, e))?;
        }
        let mut writer = csv::Writer::from_writer(buf);
        writer
            .write_record(header.iter().map(|h| stored_name(name, h)))
            .map_err(|e| CompareError::csv(&path, e))?;
        Ok(Self { path, writer })
    }

    /// A table for `dir/name` that goes on from `bytes`, the complete text
    /// of an earlier table ([`CsvOut::bytes`]; a resumed run).
    pub fn resume(dir: &Path, name: &str, bytes: Vec<u8>) -> Self {
        Self {
            path: dir.join(name),
            writer: csv::Writer::from_writer(bytes),
        }
    }

    /// Writes one row of already formatted fields.
    pub fn row<I, S>(&mut self, fields: I) -> Result<(), CompareError>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<[u8]>,
    {
        self.writer
            .write_record(fields)
            .map_err(|e| CompareError::csv(&self.path, e))
    }

    /// The complete text so far (comments, header and rows) as kept in
    /// memory and in a checkpoint: without the provenance, and with the
    /// column names of [`CHECKPOINT_NAMES`] in their stored form.
    pub fn bytes(&mut self) -> Result<&[u8], CompareError> {
        self.writer
            .flush()
            .map_err(|e| CompareError::io(&self.path, e))?;
        Ok(self.writer.get_ref())
    }

    /// Writes the table so far to its file, atomically: the comment lines,
    /// the provenance table as comment lines too
    /// ([`provenance::toml_table`]), the header with each column's name in
    /// the file, and the rows.
    pub fn save(&mut self) -> Result<(), CompareError> {
        let path = self.path.clone();
        let file = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let text = self.bytes()?;
        let (comments, rest) = text.split_at(comment_block_len(text));
        let header_end = rest
            .iter()
            .position(|&b| b == b'\n')
            .map_or(rest.len(), |k| k + 1);
        let (header, rows) = rest.split_at(header_end);
        let header = String::from_utf8_lossy(header);
        let header: Vec<&str> = header
            .trim_end_matches('\n')
            .split(',')
            .map(|h| file_name_of(&file, h))
            .collect();
        write_atomic_with(&path, |w| {
            w.write_all(comments)?;
            for line in provenance::toml_table().lines() {
                writeln!(w, "# {line}")?;
            }
            writeln!(w, "{}", header.join(","))?;
            w.write_all(rows)
        })
    }

    /// Writes the complete table to its file, atomically.
    pub fn finish(mut self) -> Result<(), CompareError> {
        self.save()
    }
}

/// The length of the leading `#` lines of a table's text.
fn comment_block_len(text: &[u8]) -> usize {
    let mut k = 0;
    while text.get(k) == Some(&b'#') {
        k = text[k..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(text.len(), |e| k + e + 1);
    }
    k
}

/// Formats a number for a CSV field: the shortest representation that
/// reads back to the same `f64`, in plain notation for magnitudes in
/// `[1e-3, 1e7)` (and 0) and in scientific notation otherwise; `NaN` for a
/// missing value.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x == 0.0 || (1e-3..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A CSV file read back: the TOML text of its `# ` lines, its
/// provenance, its header and its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// The comment lines with `# ` removed, joined by newlines, up to the
    /// provenance table.
    pub params: String,
    /// The `schema_version` and `source_revision` of the comment lines'
    /// provenance table, if they have one ([`provenance::read_table`]).
    pub provenance: Option<(u32, String)>,
    /// Column names.
    pub header: Vec<String>,
    /// Data rows.
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Index of a column by name.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// A column parsed as numbers (`None` if missing or unparsable).
    pub fn numbers(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.column(name)?;
        self.rows.iter().map(|r| r.get(k)?.parse().ok()).collect()
    }
}

/// Reads a CSV written by [`CsvOut`].
pub fn read_csv(path: &Path) -> Result<CsvTable, CompareError> {
    let text = std::fs::read_to_string(path).map_err(|e| CompareError::io(path, e))?;
    let comments: Vec<&str> = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.strip_prefix("# ").unwrap_or(l.trim_start_matches('#')))
        .collect();
    let table = format!("[{}]", provenance::TABLE);
    let split = comments
        .iter()
        .position(|l| *l == table)
        .unwrap_or(comments.len());
    let provenance = provenance::read_table(&comments.join("\n"));
    let params = &comments[..split];
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header = rdr
        .headers()
        .map_err(|e| CompareError::csv(path, e))?
        .iter()
        .map(String::from)
        .collect();
    let mut rows = Vec::new();
    for r in rdr.records() {
        rows.push(
            r.map_err(|e| CompareError::csv(path, e))?
                .iter()
                .map(String::from)
                .collect(),
        );
    }
    Ok(CsvTable {
        params: params.join("\n"),
        provenance,
        header,
        rows,
    })
}

/// Writes a text file, atomically ([`write_atomic`]).
pub fn write_text(path: &Path, text: &str) -> Result<(), CompareError> {
    write_atomic(path, text.as_bytes())
}

/// Creates a folder and its parents.
pub fn create_dir(path: &Path) -> Result<(), CompareError> {
    std::fs::create_dir_all(path).map_err(|e| CompareError::io(path, e))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_with_parameter_header() {
        let dir = tempfile::tempdir().unwrap();
        let params = "eps = 0.98\nseed = 7";
        let mut w = CsvOut::create(dir.path(), "a.csv", params, &["t_ms", "x"]).unwrap();
        w.row([num(1.5), num(f64::NAN)]).unwrap();
        w.row(["2", "3"]).unwrap();
        w.finish().unwrap();
        let t = read_csv(&dir.path().join("a.csv")).unwrap();
        assert_eq!(t.params, params);
        assert_eq!(
            t.provenance,
            Some((
                provenance::OUTPUT_SCHEMA,
                provenance::SOURCE_REVISION.into()
            ))
        );
        assert_eq!(t.header, vec!["t_ms", "x"]);
        assert_eq!(t.rows, vec![vec!["1.5", "NaN"], vec!["2", "3"]]);
        assert_eq!(t.numbers("t_ms").unwrap(), vec![1.5, 2.0]);
        assert!(t.numbers("y").is_none());
    }

    #[test]
    fn numbers_round_trip_and_stay_short() {
        for x in [
            0.0,
            0.5,
            -2.25,
            1e-17,
            1.3877787807814457e-17,
            6.02e23,
            123456.789,
            1e7,
            9.99e-4,
        ] {
            let s = num(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(num(1e-17), "1e-17");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(f64::NAN), "NaN");
    }

    /// Files in a folder, sorted.
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_write_failing_midway_leaves_no_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("table.csv");
        // 100 kB, more than the writer's buffer, so some bytes reach the
        // temporary file before the failure.
        let e = write_atomic_with(&p, |w| {
            w.write_all(&[b'x'; 100_000])?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("table.csv: disk full"), "{e}");
        assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
        // Over an existing file: the old version stays, whole.
        write_atomic(&p, b"old").unwrap();
        write_atomic_with(&p, |w| {
            w.write_all(b"new, half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(names(dir.path()), vec!["table.csv"]);
    }

    #[test]
    fn temporaries_are_unique_and_only_a_dead_process_s_own_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("energy.csv");
        let (a, b) = (temporary_path(&p), temporary_path(&p));
        assert_ne!(a, b, "two writes of one file share no temporary");
        let me = std::process::id();
        let a_name = a.file_name().unwrap().to_str().unwrap();
        assert!(a_name.starts_with(&format!(".compare-{me}-")), "{a_name}");
        assert!(a_name.ends_with(".energy.csv.tmp"), "{a_name}");
        // What a process 4242 killed while writing left, and files of
        // others with similar names.
        for name in [
            ".compare-4242-17.energy.csv.tmp",
            ".compare-4242-3.disks.pvd.tmp",
            ".compare-42424-1.energy.csv.tmp",
            ".compare-4242-x.energy.csv.tmp",
            ".compare-4242-1.tmp",
            "notes.tmp",
            "energy.csv.tmp",
            "energy.csv",
        ] {
            std::fs::write(dir.path().join(name), "x").unwrap();
        }
        std::fs::create_dir(dir.path().join(".compare-4242-5.vtk.tmp")).unwrap();
        assert_eq!(remove_temporaries_of(dir.path(), 4242).unwrap(), 2);
        assert_eq!(
            names(dir.path()),
            vec![
                ".compare-4242-1.tmp",
                ".compare-4242-5.vtk.tmp",
                ".compare-4242-x.energy.csv.tmp",
                ".compare-42424-1.energy.csv.tmp",
                "energy.csv",
                "energy.csv.tmp",
                "notes.tmp"
            ]
        );
        assert_eq!(
            remove_temporaries_of(&dir.path().join("none"), 4242).unwrap(),
            0
        );
    }

    /// A pid that no process has: above the kernel's largest
    /// (`/proc/sys/kernel/pid_max` is at most 2^22).
    pub(crate) const DEAD_PID: u32 = 4_194_305;

    #[test]
    fn csv_is_written_only_when_saved_and_resumes_from_its_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let mut w = CsvOut::create(dir.path(), "a.csv", "seed = 1", &["t", "x"]).unwrap();
        w.row(["0", "1"]).unwrap();
        assert!(names(dir.path()).is_empty(), "nothing on disk before save");
        w.save().unwrap();
        let first = w.bytes().unwrap().to_vec();
        assert_eq!(first, b"# seed = 1\nt,x\n0,1\n");
        // The file has the provenance between the parameters and the
        // header; what is kept (and checkpointed) has not.
        let file = std::fs::read_to_string(dir.path().join("a.csv")).unwrap();
        let prov: String = provenance::toml_table()
            .lines()
            .map(|l| format!("# {l}\n"))
            .collect();
        assert_eq!(file, format!("# seed = 1\n{prov}t,x\n0,1\n"));
        // A resumed table goes on where the saved one stopped.
        let mut r = CsvOut::resume(dir.path(), "a.csv", first);
        r.row(["1", "2,5"]).unwrap();
        r.finish().unwrap();
        let t = read_csv(&dir.path().join("a.csv")).unwrap();
        assert_eq!(t.rows, vec![vec!["0", "1"], vec!["1", "2,5"]]);
        assert_eq!(names(dir.path()), vec!["a.csv"]);
    }

    #[test]
    fn checkpointed_tables_keep_their_former_names_in_memory_only() {
        let dir = tempfile::tempdir().unwrap();
        let mut w =
            CsvOut::create(dir.path(), "centre.csv", "n = 1", &["t_ms", "vy_com_m_s"]).unwrap();
        w.row(["0", "1"]).unwrap();
        let kept = w.bytes().unwrap().to_vec();
        assert_eq!(kept, b"# n = 1\nt_ms,vy_cm\n0,1\n");
        w.save().unwrap();
        let path = dir.path().join("centre.csv");
        assert_eq!(read_csv(&path).unwrap().header, ["t_ms", "vy_com_m_s"]);
        // Resumed from the kept bytes (a checkpoint), the file has the
        // current names again.
        let mut r = CsvOut::resume(dir.path(), "centre.csv", kept);
        r.row(["1", "2"]).unwrap();
        r.finish().unwrap();
        let t = read_csv(&path).unwrap();
        assert_eq!(t.header, ["t_ms", "vy_com_m_s"]);
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.params, "n = 1");
        // Another table of the same column names is written as named.
        let mut o = CsvOut::create(dir.path(), "other.csv", "", &["vy_com_m_s"]).unwrap();
        assert!(o.bytes().unwrap().starts_with(b"vy_com_m_s\n"));
    }

    #[test]
    fn missing_file_names_its_path() {
        let e = read_csv(Path::new("no/such/file.csv")).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot access no/such/file.csv"),
            "{e}"
        );
    }
}
