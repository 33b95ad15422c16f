//! Event-driven engine for hard, inelastic, rough disks (in progress).
