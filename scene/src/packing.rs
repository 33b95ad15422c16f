//! Initial packings (in progress).
