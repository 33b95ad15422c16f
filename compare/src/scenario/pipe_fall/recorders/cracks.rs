//! Cracks (clear gaps spanning the pipe, [`crate::observables::cracks`]) at
//! every sample (`cracks.csv`, each with its track); at the end the tracks
//! (`crack_tracks.csv`) and the summary's counts and widest crack.

use super::{End, Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::cracks::{find_cracks, CrackTracker};
use crate::output::{num, CsvOut};
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::PipeFallResult;

#[derive(Debug, Clone)]
pub struct CrackRecorder {
    pub tracker: CrackTracker,
}

impl Recorder for CrackRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        let cracks = find_cracks(s.snap, &s.setup.pipe, &s.setup.crack_params);
        let ids = self.tracker.update(s.t, &cracks);
        for (c, &id) in cracks.iter().zip(&ids) {
            tables.cracks.row([
                num(s.tm),
                id.to_string(),
                num(c.y * 1e3),
                num(c.y_lo * 1e3),
                num(c.y_hi * 1e3),
                num(c.width * 1e3),
                num(c.min_width * 1e3),
                c.disks_above.to_string(),
                c.disks_below.to_string(),
            ])?;
        }
        m.cracks = cracks.len();
        Ok(())
    }

    fn finish(&self, end: &End<'_>, result: &mut PipeFallResult) -> Result<(), CompareError> {
        let tracks = self.tracker.tracks();
        let mut csv = CsvOut::create(
            end.out,
            "crack_tracks.csv",
            &end.setup.toml,
            &crate::scenario::pipe_fall::columns::CRACK_TRACKS,
        )?;
        for tr in tracks {
            csv.row([
                tr.id.to_string(),
                num(tr.t_first * 1e3),
                num(tr.t_last * 1e3),
                num(tr.lifetime() * 1e3),
                num(tr.y_first * 1e3),
                num(tr.y_last * 1e3),
                num(tr.max_width * 1e3),
                tr.samples.to_string(),
            ])?;
        }
        csv.finish()?;
        result.cracks = tracks.len();
        result.cracks_1ms = self.tracker.lasting(1e-3);
        result.widest_crack = tracks
            .iter()
            .max_by(|a, b| a.max_width.total_cmp(&b.max_width).then(b.id.cmp(&a.id)))
            .map(|tr| {
                (
                    tr.y_first * 1e3,
                    tr.max_width * 1e3,
                    tr.t_first * 1e3,
                    tr.lifetime() * 1e3,
                )
            });
        Ok(())
    }
}
