//! Queries on CCGs; each one that needs a conic solve returns a sound answer.

pub mod emptiness;
pub mod hull;
pub mod polygon;
pub mod support;
pub mod volume;
