//! The paper's experiments: AUV formation and drone fire detection, figures and summaries

pub mod plot;
