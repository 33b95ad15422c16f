//! Events: a small `Copy` type named by its source (DynamO's habit), never
//! an integer code.

/// A coordinate axis (for cell crossings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
}

impl Axis {
    /// 0 for x, 1 for y.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
        }
    }
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EventKind {
    /// Disk `particle` collided with disk `partner`.
    Pair {
        /// The other disk.
        partner: usize,
    },
    /// Disk `particle` collided with a wall.
    Wall {
        /// The wall index in the scene.
        wall: usize,
    },
    /// Disk `particle` moved into a neighbouring cell of the cell list.
    CellCrossing {
        /// The axis it crossed along.
        axis: Axis,
        /// `true` towards larger coordinates.
        forward: bool,
    },
    /// Disk `particle` left its neighbour-list shell and rebuilt its list
    /// ([`crate::Neighbours::List`]).
    ShellExit,
    /// Disk `particle` fell below the outflow level and left the simulation.
    Outflow,
}

/// One processed event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Simulated time, s.
    pub time: f64,
    /// The disk whose event it was (scene index).
    pub particle: usize,
    /// What happened.
    pub kind: EventKind,
}

impl Event {
    /// True for pair and wall collisions.
    pub fn is_collision(&self) -> bool {
        matches!(self.kind, EventKind::Pair { .. } | EventKind::Wall { .. })
    }
}
