//! The pile's state at every sample in one row (`pile.csv`): the core's
//! packing fraction, the cracks, the dilution bands and whether there is a
//! dynamic arch, the series the engine comparison reads
//! (`super::super::both`). Measured by the recorders before it; it keeps
//! nothing.

use super::{Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::output::num;
use crate::scenario::pipe_fall::outputs::Tables;

#[derive(Debug, Clone, Copy)]
pub struct PileRecorder;

impl Recorder for PileRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        tables.pile.row([
            num(s.tm),
            num(m.phi_core),
            m.cracks.to_string(),
            m.bands.to_string(),
            u8::from(m.arch).to_string(),
        ])
    }
}
