//! The files a pipe-fall run writes besides its figures and frames: the
//! per-sample CSV tables ([`Tables`], kept in memory, written whole and
//! atomically at each checkpoint and at the end, and carried by the
//! checkpoint in the order of [`Tables::NAMES`]), `params.toml`,
//! `summary.csv` and `timing.toml`. The recorders write the tables' rows
//! ([`super::recorders`]); each table's columns are its recorder's.

use super::columns;
use super::summary::PipeFallResult;
use crate::error::CompareError;
use crate::output::{provenance, write_text, CsvOut};
use std::path::Path;

/// The per-sample tables.
pub struct Tables {
    pub energy: CsvOut,
    pub centre: CsvOut,
    pub velocity: CsvOut,
    pub packing: CsvOut,
    pub cracks: CsvOut,
    pub spin: CsvOut,
    pub snapshots: CsvOut,
    pub stress: CsvOut,
    pub bands: CsvOut,
    pub arch: CsvOut,
    pub pile: CsvOut,
}

impl Tables {
    /// The file names, in the order of [`Tables::all`] (and of the
    /// checkpoint).
    pub const NAMES: [&'static str; 11] = [
        "energy.csv",
        "centre.csv",
        "velocity.csv",
        "packing.csv",
        "cracks.csv",
        "spin.csv",
        "snapshots.csv",
        "stress.csv",
        "bands.csv",
        "arch.csv",
        "pile.csv",
    ];

    /// New, empty tables in `out`, headed by the parameters `toml`.
    pub fn create(out: &Path, toml: &str) -> Result<Self, CompareError> {
        let t = |k: usize, columns: &[&str]| CsvOut::create(out, Self::NAMES[k], toml, columns);
        Ok(Self {
            energy: t(0, &columns::ENERGY)?,
            centre: t(1, &columns::CENTRE)?,
            velocity: t(2, &columns::VELOCITY)?,
            packing: t(3, &columns::PACKING)?,
            cracks: t(4, &columns::CRACKS)?,
            spin: t(5, &columns::SPIN)?,
            snapshots: t(6, &columns::SNAPSHOTS)?,
            stress: t(7, &columns::STRESS)?,
            bands: t(8, &columns::BANDS)?,
            arch: t(9, &columns::ARCH)?,
            pile: t(10, &columns::PILE)?,
        })
    }

    fn all(&mut self) -> [&mut CsvOut; 11] {
        [
            &mut self.energy,
            &mut self.centre,
            &mut self.velocity,
            &mut self.packing,
            &mut self.cracks,
            &mut self.spin,
            &mut self.snapshots,
            &mut self.stress,
            &mut self.bands,
            &mut self.arch,
            &mut self.pile,
        ]
    }

    /// The tables so far, in the order of [`Tables::NAMES`].
    pub fn bytes(&mut self) -> Result<Vec<Vec<u8>>, CompareError> {
        self.all()
            .into_iter()
            .map(|w| w.bytes().map(<[u8]>::to_vec))
            .collect()
    }

    /// Tables that go on from `bytes` ([`Tables::bytes`]); the message
    /// says what is wrong if there are not as many as tables.
    pub fn resume(out: &Path, bytes: Vec<Vec<u8>>) -> Result<Self, String> {
        let n = bytes.len();
        let tables: [Vec<u8>; 11] = bytes
            .try_into()
            .map_err(|_| format!("it holds {n} CSV tables, expected 11"))?;
        let [energy, centre, velocity, packing, cracks, spin, snapshots, stress, bands, arch, pile] =
            tables;
        let t = |k: usize, b: Vec<u8>| CsvOut::resume(out, Self::NAMES[k], b);
        Ok(Self {
            energy: t(0, energy),
            centre: t(1, centre),
            velocity: t(2, velocity),
            packing: t(3, packing),
            cracks: t(4, cracks),
            spin: t(5, spin),
            snapshots: t(6, snapshots),
            stress: t(7, stress),
            bands: t(8, bands),
            arch: t(9, arch),
            pile: t(10, pile),
        })
    }

    /// The first table (by its index in [`Tables::NAMES`]) whose text does
    /// not begin with `header` ([`header`]), if there is one.
    pub fn headed_otherwise(&mut self, header: &[u8]) -> Option<usize> {
        self.all()
            .into_iter()
            .position(|w| w.bytes().map_or(true, |b| !b.starts_with(header)))
    }

    /// Writes every table so far, each atomically.
    pub fn save(&mut self) -> Result<(), CompareError> {
        self.all().into_iter().try_for_each(CsvOut::save)
    }

    pub fn finish(mut self) -> Result<(), CompareError> {
        self.save()
    }
}

/// The comment lines every table of a run with the parameters `toml`
/// begins with ([`CsvOut::create`]).
pub fn header(toml: &str) -> Vec<u8> {
    toml.lines()
        .flat_map(|l| format!("# {l}\n").into_bytes())
        .collect()
}

/// Writes the run's `params.toml`: the parameters' TOML under
/// `scenario = "pipe-fall"`, a scenario file that reruns the run, then
/// the provenance table.
pub fn write_params(out: &Path, toml: &str) -> Result<(), CompareError> {
    write_text(
        &out.join("params.toml"),
        &provenance::with_table(&format!("scenario = \"pipe-fall\"\n{toml}")),
    )
}

/// Writes `summary.csv` (the summary's fields, one row) and `timing.toml`
/// (the wall time, which only it holds).
pub fn write_summary(out: &Path, toml: &str, result: &PipeFallResult) -> Result<(), CompareError> {
    let summary = result.summary();
    let mut s = CsvOut::create(
        out,
        "summary.csv",
        toml,
        &summary
            .fields
            .iter()
            .map(|f| f.0.as_str())
            .collect::<Vec<_>>(),
    )?;
    s.row(summary.fields.iter().map(|f| f.1.as_str()))?;
    s.finish()?;
    let wall_s = result.wall_s;
    write_text(
        &out.join("timing.toml"),
        &format!(
            "wall_s = {}\nevents = {}\nevents_per_s = {}\n",
            wall_s,
            result.events,
            result.events as f64 / wall_s.max(1e-9)
        ),
    )
}
