//! # ccg-reduce: sound order reduction and the compact broadcast message
//!
//! * [`planar`]: `ord_red` in the plane [RS, Sec. 2.5.2] — an adaptive enclosing
//!   polygon with `2n − 2` sides built from certified support lines, whose
//!   constrained-zonotope form [Scott16, Thm. 1] has order `n`.
//! * [`message`]: the bandwidth-limited message of `6·n_transmit − 4` numbers
//!   (the polygon's normals, offsets and centre), with a documented byte layout.
//! * [`nd`]: `ord_red` in `ℝⁿ` (in \[RS\], `n = 2N`): a guaranteed outer bound
//!   of bounded order.
//!
//! Every reduction here returns an **outer** bound of its input.
//!
//! Layering: depends on `ccg-core` only, and deliberately knows nothing of
//! the observer that uses it (`cargo xtask tidy` keeps the observer's
//! vocabulary out of its sources). What the coordinates mean is the
//! caller's business: it passes the template directions
//! ([`NdReduceOptions::template_directions`]) and the message period
//! ([`message::bits_per_second`]).

pub mod coupling;
mod error;
pub mod message;
pub mod nd;
pub mod planar;

pub use error::{MessageError, ReduceError, Result};
pub use message::{Precision, decode, encode, message_bits, numbers_per_message};
pub use nd::{
    EliminationOrder, GeneratorSort, NdMethod, NdReduceOptions, NdReduceReport, reduce_outer,
    reduce_outer_report, simplify_exact,
};
pub use planar::{Polygon, PolygonOptions, Selection, enclosing_polygon, reduce_planar};
