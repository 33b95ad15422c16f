//! The keyword parameters of the pipe-fall scenario: the side walls, the
//! neighbour search, the preparation, the engine, and the names of the
//! event queues.

use serde::{Deserialize, Serialize};

/// The side walls of the pipe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallKind {
    /// Flat walls (lines), the paper's (default).
    #[default]
    Flat,
    /// Rough walls: each side wall lined with a row of immobile wall disks
    /// (`scene::rough_wall`), taking the wall's material.
    Rough,
}

crate::params::keyword_enum!(WallKind { Flat => "flat", Rough => "rough" });

/// The event-driven engine's neighbour search (`ed::Neighbours`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Search {
    /// The engine's choice from the packing fraction (the default):
    /// neighbour lists for the dense pile.
    #[default]
    Auto,
    /// The cell list.
    Cells,
    /// Neighbour lists with the engine's default shell.
    Lists,
}

impl Search {
    /// The engine's setting.
    pub fn neighbours(self) -> ed::Neighbours {
        match self {
            Self::Auto => ed::Neighbours::Auto,
            Self::Cells => ed::Neighbours::CellList,
            Self::Lists => ed::Neighbours::List {
                shell: ed::Neighbours::DEFAULT_SHELL,
            },
        }
    }
}

/// How the pile is prepared before `t = 0` (`docs/pipe-fall.md`,
/// "Protocol").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Prep {
    /// The paper's: the geometric packing run elastic and frictionless on
    /// the bottom, `sqrt(<v^2>)` held at `v_rms`, until its stress profile
    /// is stationary (it then carries its weight). The default.
    #[default]
    Dynamic,
    /// The geometric packing as it is (every contact at `1 + 1e-9` of its
    /// distance, random velocities): it carries no weight.
    Geometric,
}

crate::params::keyword_enum!(Prep {
    Dynamic => "dynamic",
    Geometric => "geometric",
});

/// Which engine runs the pipe (`docs/pipe-fall.md`, "The pipe in the
/// DEM").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EngineKind {
    /// The event-driven hard-disk engine (the default).
    #[default]
    Ed,
    /// The soft-sphere reference (spring-dashpot contacts of duration
    /// `dem_t_c`).
    Dem,
    /// Both, into `OUT/ed` and `OUT/dem`, and their comparison into `OUT`.
    Both,
}

crate::params::keyword_enum!(EngineKind {
    Ed => "ed",
    Dem => "dem",
    Both => "both",
});

crate::params::keyword_enum!(Search {
    Auto => "auto",
    Cells => "cells",
    Lists => "lists",
});

/// Names the engine's queue kinds may have (the ones the engine knows are
/// offered).
pub(super) const QUEUE_WORDS: [&str; 3] = ["binary_heap", "tournament", "calendar"];

/// A queue kind from its name (the engine's serde name).
pub fn parse_queue(word: &str) -> Option<ed::QueueKind> {
    toml::Value::String(word.to_string()).try_into().ok()
}

/// The name of a queue kind (the engine's serde name).
pub fn queue_name(q: ed::QueueKind) -> String {
    match toml::Value::try_from(q) {
        Ok(toml::Value::String(s)) => s,
        _ => format!("{q:?}"),
    }
}
