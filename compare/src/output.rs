//! Output files of a run: CSV tables that carry the run's parameters, and
//! the parameter file beside them.
//!
//! Convention (documented in `docs/pipe-fall.md`): every output folder has a
//! `params.toml` holding every parameter of the run, the seed included, and
//! every CSV file starts with the same TOML document as comment lines, each
//! prefixed by `# `, followed by one header row and the data rows. A CSV
//! therefore stands on its own: strip the `# ` lines to get the parameters
//! back ([`read_csv`] does), and any CSV reader that skips `#` comments
//! (the `csv` crate with `comment(Some(b'#'))`, pandas with `comment='#'`)
//! reads the table.

use crate::error::CompareError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A CSV file being written.
pub struct CsvOut {
    path: PathBuf,
    writer: csv::Writer<BufWriter<File>>,
}

impl CsvOut {
    /// Creates `dir/name`, writes `params` (a TOML document) as `# ` comment
    /// lines and the header row.
    pub fn create(
        dir: &Path,
        name: &str,
        params: &str,
        header: &[&str],
    ) -> Result<Self, CompareError> {
        let path = dir.join(name);
        let file = File::create(&path).map_err(|e| CompareError::io(&path, e))?;
        let mut buf = BufWriter::new(file);
        for line in params.lines() {
            writeln!(buf, "# {line}").map_err(|e| CompareError::io(&path, e))?;
        }
        let mut writer = csv::Writer::from_writer(buf);
        writer
            .write_record(header)
            .map_err(|e| CompareError::csv(&path, e))?;
        Ok(Self { path, writer })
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

    /// Flushes and closes the file.
    pub fn finish(mut self) -> Result<(), CompareError> {
        self.writer
            .flush()
            .map_err(|e| CompareError::io(&self.path, e))
    }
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

/// A CSV file read back: the TOML text of its `# ` lines, its header and
/// its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// The comment lines with `# ` removed, joined by newlines.
    pub params: String,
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
    let params: Vec<&str> = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.strip_prefix("# ").unwrap_or(l.trim_start_matches('#')))
        .collect();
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
        header,
        rows,
    })
}

/// Writes a text file.
pub fn write_text(path: &Path, text: &str) -> Result<(), CompareError> {
    std::fs::write(path, text).map_err(|e| CompareError::io(path, e))
}

/// Creates a folder and its parents.
pub fn create_dir(path: &Path) -> Result<(), CompareError> {
    std::fs::create_dir_all(path).map_err(|e| CompareError::io(path, e))
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn missing_file_names_its_path() {
        let e = read_csv(Path::new("no/such/file.csv")).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot access no/such/file.csv"),
            "{e}"
        );
    }
}
