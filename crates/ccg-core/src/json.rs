//! JSON layout of a CCG (feature `serde`). Filled in by the serde work.
