//! The engine's errors.
//!
//! Every message says what was wrong and what was expected. An error from
//! [`crate::Engine::step`] or [`crate::Engine::run_until`] leaves the engine
//! in an unspecified (but memory-safe) state: stop the run.

use scene::SceneError;
use std::fmt;

/// A number in short form for messages: at most 6 significant digits,
/// written plainly while `1e-4 <= |v| < 1e6` and as `me±n` otherwise, so
/// that `1e300` reads `1e300` and not as 301 digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() || v == 0.0 {
            return write!(f, "{v}");
        }
        let a = v.abs();
        let trim = |s: &str| -> String {
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s.to_string()
            }
        };
        if (1e-4..1e6).contains(&a) {
            let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
            let s = format!("{v:.decimals$}");
            // Rounding up may reach 1e6 (999999.5): still 7 digits at most.
            write!(f, "{}", trim(&s))
        } else {
            let s = format!("{v:.5e}");
            let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
            write!(f, "{}e{e}", trim(m))
        }
    }
}

/// What can go wrong when building or running the event-driven engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EdError {
    /// The scene failed [`scene::Scene::validate`].
    #[error("invalid scene: {0}")]
    Scene(#[from] SceneError),

    /// A parameter of [`crate::EdParams`] out of its range.
    #[error("engine parameter {param} = {} is out of range, expected {expected}", Short(*.value))]
    Param {
        /// Which parameter, e.g. "t_c".
        param: &'static str,
        /// The value found.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },

    /// An outflow level was set in a scene that is periodic in y.
    #[error("the scene has an outflow level at y = {} m but is periodic in y, expected an outflow only in a scene open in y", Short(*.outflow_y))]
    OutflowPeriodicY {
        /// The outflow level, m.
        outflow_y: f64,
    },

    /// The event rate ran away: the collapse guard stopped the run.
    #[error(
        "inelastic collapse suspected at t = {} s: {events} events among {n_active} particles \
         within {} s of simulated time, i.e. {} events per particle per second, \
         above the ceiling of {}; switch the TC model on (EdParams::t_c > 0; Luding and McNamara, \
         Granular Matter 1, 113 (1998)) or lengthen its EdParams::t_c if it is on, or, if the rate is \
         physical, raise collapse_guard.max_event_rate_hz",
        Short(*.time), Short(*.window_s), Short(*.rate_hz), Short(*.max_rate_hz)
    )]
    InelasticCollapse {
        /// Simulated time at which the guard fired, s.
        time: f64,
        /// Events processed in the window (collisions, crossings, stale events).
        events: u64,
        /// Active particles during the window.
        n_active: usize,
        /// Simulated time the window spanned, s.
        window_s: f64,
        /// The measured rate, events per particle per second.
        rate_hz: f64,
        /// The configured ceiling, events per particle per second.
        max_rate_hz: f64,
    },

    /// A predicted event time, or a particle state, is not a finite number.
    #[error("non-finite {what} for particle {particle} at t = {} s, expected finite numbers (the state has overflowed or been corrupted)", Short(*.time))]
    NonFinite {
        /// What was not finite, e.g. "pair event time".
        what: &'static str,
        /// The particle concerned.
        particle: usize,
        /// Simulated time, s.
        time: f64,
    },

    /// A neighbour list outgrew the capacity computed from the radii (only
    /// possible with overlapping disks, i.e. a corrupted state).
    #[error("the neighbour list of particle {particle} at t = {} s needs more than {capacity} entries, expected at most that many non-overlapping disks within its shell (are disks overlapping?)", Short(*.time))]
    NeighbourListFull {
        /// The particle whose list is full.
        particle: usize,
        /// The capacity, entries.
        capacity: usize,
        /// Simulated time, s.
        time: f64,
    },

    /// A cell of the engine's grid would hold more disks than its slots
    /// may grow to (only in a very dilute scene, whose grid is capped at a
    /// few cells per disk so its cells are many diameters wide, with the
    /// disks crowding into one of them).
    #[error("cell {cell} of the engine's grid would hold more than {max} disks when disk {particle} enters at t = {} s, expected at most {max} per cell (a very dilute scene whose disks crowd into one of its wide cells: give it a smaller domain)", Short(*.time))]
    CellFull {
        /// The cell's index (row-major).
        cell: usize,
        /// The disks the cell holds, the most it could take.
        max: usize,
        /// The disk that could not enter (scene index).
        particle: usize,
        /// Simulated time, s.
        time: f64,
    },

    /// The radii are too unequal for neighbour lists of bounded length.
    #[error("neighbour lists would need {capacity} entries per disk (radii from {} m to {} m), expected at most {max}; use Neighbours::CellList (or Auto) for such unequal radii", Short(*.a_min), Short(*.a_max))]
    ListCapacity {
        /// The capacity the radii call for.
        capacity: usize,
        /// The largest accepted.
        max: usize,
        /// Smallest radius, m.
        a_min: f64,
        /// Largest radius, m.
        a_max: f64,
    },

    /// The scene has more disks than neighbour-list entries can index.
    #[error(
        "{n} disks, expected fewer than {max} with neighbour lists (use Neighbours::CellList)"
    )]
    TooManyDisks {
        /// Disks in the scene.
        n: usize,
        /// The limit.
        max: usize,
    },

    /// `run_until` was asked to go back in time, or to a non-finite time.
    #[error("cannot run until t = {} s from t = {} s, expected a finite time not before the current one", Short(*.target), Short(*.now))]
    TargetTime {
        /// The requested time, s.
        target: f64,
        /// The engine's current time, s.
        now: f64,
    },

    /// A wall index that does not exist.
    #[error("wall index {wall} is out of range, expected an index below {n_walls}")]
    WallIndex {
        /// The index given.
        wall: usize,
        /// The number of walls.
        n_walls: usize,
    },

    /// `set_materials` was given the wrong number of wall materials.
    #[error("{given} wall materials given, expected one per wall ({expected})")]
    WallMaterialCount {
        /// How many were given.
        given: usize,
        /// How many walls there are.
        expected: usize,
    },

    /// A material parameter out of its range.
    #[error("{owner}: {param} = {} is out of range, expected {expected}", Short(*.value))]
    Material {
        /// "disk-disk material" or "wall 3".
        owner: String,
        /// "eps", "mu" or "beta0".
        param: &'static str,
        /// The value found.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },

    /// A checkpoint that cannot be read or resumed: not a checkpoint,
    /// another format version, truncated, corrupted or inconsistent.
    #[error("invalid engine checkpoint: {0}")]
    Checkpoint(String),
}

/// Checks a material's ranges (the same rules as scene validation).
pub(crate) fn check_material(
    owner: impl Fn() -> String,
    m: &scene::Material,
) -> Result<(), EdError> {
    // The ranges are the material's own (scene's Material::check).
    m.check().map_err(|f| EdError::Material {
        owner: owner(),
        param: f.param,
        value: f.value,
        expected: f.expected,
    })
}

#[cfg(test)]
mod tests {
    use super::Short;

    #[test]
    fn short_numbers_have_at_most_six_significant_digits() {
        let s = |v: f64| Short(v).to_string();
        assert_eq!(s(1e300), "1e300");
        assert_eq!(s(-2.9539884854152646e-11), "-2.95399e-11");
        assert_eq!(s(1e-8), "1e-8");
        assert_eq!(s(0.0005), "0.0005");
        assert_eq!(s(12.5), "12.5");
        assert_eq!(s(1.0 / 3.0), "0.333333");
        assert_eq!(s(123456.7), "123457");
        assert_eq!(s(2.5e6), "2.5e6");
        assert_eq!(s(0.0), "0");
        assert_eq!(s(f64::INFINITY), "inf");
        assert_eq!(s(f64::NAN), "NaN");
    }
}
