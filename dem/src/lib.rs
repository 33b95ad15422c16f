//! Soft-sphere DEM reference on rapier2d (in progress: nothing here works yet).
