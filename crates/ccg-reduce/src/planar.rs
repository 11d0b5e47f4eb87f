//! Planar order reduction (to be written).
