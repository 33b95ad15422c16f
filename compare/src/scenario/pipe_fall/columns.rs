//! The columns of pipe-fall's tables, one list per file, in the order
//! the recorders write them (`docs/output-formats.md` gives each column's
//! meaning and unit). The tables ([`super::outputs::Tables`]) are opened
//! with them and the recorders ([`super::recorders`]) fill them.

/// The columns of `energy.csv`.
pub const ENERGY: [&str; 13] = [
    "t_ms",
    "e_trans_J_m",
    "e_rot_J_m",
    "e_pot_J_m",
    "e_diss_J_m",
    "e_total_J_m",
    "balance_J_m",
    "balance_rel",
    "n_present",
    "collisions",
    "collisions_window",
    "activity_mean",
    "activity_max",
];

/// The columns of `centre.csv`.
pub const CENTRE: [&str; 8] = [
    "t_ms",
    "y_com_mm",
    "y_free_mm",
    "lag_mm",
    "vy_com_m_s",
    "vy_free_m_s",
    "vy_wall_m_s",
    "vy_centre_m_s",
];

/// The columns of `velocity.csv`.
pub const VELOCITY: [&str; 4] = ["t_ms", "x_mm", "vy_m_s", "n"];

/// The columns of `packing.csv`.
pub const PACKING: [&str; 3] = ["t_ms", "y_mm", "phi"];

/// The columns of `cracks.csv`.
pub const CRACKS: [&str; 9] = [
    "t_ms",
    "track",
    "y_mm",
    "y_lo_mm",
    "y_hi_mm",
    "width_mm",
    "min_width_mm",
    "disks_above",
    "disks_below",
];

/// The columns of `crack_tracks.csv`.
pub const CRACK_TRACKS: [&str; 8] = [
    "track",
    "t_first_ms",
    "t_last_ms",
    "lifetime_ms",
    "y_first_mm",
    "y_last_mm",
    "max_width_mm",
    "samples",
];

/// The columns of `spin.csv`.
pub const SPIN: [&str; 4] = ["t_ms", "c_neighbour", "c_active", "active_pairs"];

/// The columns of `snapshots.csv`.
pub const SNAPSHOTS: [&str; 9] = [
    "t_ms",
    "id",
    "x_mm",
    "y_mm",
    "vx_m_s",
    "vy_m_s",
    "spin_rad_s",
    "radius_mm",
    "activity",
];

/// The columns of `stress.csv`.
pub const STRESS: [&str; 11] = [
    "phase",
    "t_ms",
    "y_mm",
    "sigma_xx_Pa",
    "sigma_yy_Pa",
    "sigma_xy_Pa",
    "sigma_yy_kinetic_Pa",
    "sigma_yy_err_Pa",
    "weight_above_Pa",
    "collisions",
    "counted",
];

/// The columns of `bands.csv`.
pub const BANDS: [&str; 6] = [
    "t_ms",
    "track",
    "y_mm",
    "opening_mm",
    "disks_above",
    "disks_below",
];

/// The columns of `arch.csv`.
pub const ARCH: [&str; 9] = [
    "t_ms",
    "arch",
    "y_lo_mm",
    "y_hi_mm",
    "activity_mean",
    "sigma_yy_Pa",
    "vy_arch_m_s",
    "vy_below_m_s",
    "spin_neighbour",
];

/// The columns of `pile.csv`.
pub const PILE: [&str; 5] = ["t_ms", "phi_core", "cracks", "bands", "arch"];
