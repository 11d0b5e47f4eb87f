//! Proptest strategies and oracles for soundness tests (feature `testkit`).
