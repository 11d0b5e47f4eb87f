//! The broadcast message codec (to be written).
