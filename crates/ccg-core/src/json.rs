//! JSON layout of a CCG (feature `serde`).
//!
//! A [`Ccg`] `(G, c, A, b, C)` serializes to one object with six fields; the
//! same layout is documented on the `Serialize` impl of [`Ccg`] and in
//! `docs/ccg-json.md`:
//!
//! ```json
//! {
//!   "dim": 2,
//!   "generators": [[0.5, 0.0, 1.0], [0.0, 0.5, 1.0]],
//!   "center": [1.0, -1.0],
//!   "constraints": [[1.0, 1.0, 0.0]],
//!   "offsets": [0.5],
//!   "blocks": [{ "kind": "linf", "size": 2 }, { "kind": "l2", "size": 1 }]
//! }
//! ```
//!
//! | field | meaning | shape |
//! |---|---|---|
//! | `dim` | ambient dimension `n` | integer |
//! | `generators` | `G`, row-major: `n` rows of `n_g` numbers | `n × n_g` |
//! | `center` | `c` | `n` |
//! | `constraints` | `A`, row-major: `n_c` rows of `n_g` numbers | `n_c × n_g` |
//! | `offsets` | `b` | `n_c` |
//! | `blocks` | `C_1, …, C_p` in column order: `{"kind", "size"}` with kind `linf`, `l2`, `l1`, `second_order_cone` or `non_negative` | sizes sum to `n_g` |
//!
//! `n_g` is the sum of the block sizes (so it is defined even when `n = 0` or
//! `n_c = 0`). Numbers are JSON numbers (finite by construction; JSON has no
//! NaN or ∞). Serialization writes the shortest representation that parses
//! back to the same `f64`, so a round trip is exact.
//!
//! Deserialization is strict: all six fields are required, unknown fields are
//! rejected, every row length is checked against `n_g`, block sizes must be
//! positive, and the set is then built by [`Ccg::new`] (which merges adjacent
//! `linf` blocks). Errors name the offending field, e.g. `"generators" has 3
//! rows but "dim" is 2`.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::block::Block;
use crate::ccg::Ccg;

/// The wire form (owned; built from and checked into a [`Ccg`]).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CcgJson {
    dim: usize,
    generators: Vec<Vec<f64>>,
    center: Vec<f64>,
    constraints: Vec<Vec<f64>>,
    offsets: Vec<f64>,
    blocks: Vec<Block>,
}

fn rows(m: faer::MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Checks the shape of `rows` (`expected_rows × n_g`), naming `field`.
fn check_rows(
    field: &str,
    rows: &[Vec<f64>],
    expected_rows: usize,
    rows_what: &str,
    n_g: usize,
) -> Result<(), String> {
    if rows.len() != expected_rows {
        return Err(format!(
            "\"{field}\" has {} rows but {rows_what} is {expected_rows}",
            rows.len()
        ));
    }
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != n_g) {
        return Err(format!(
            "\"{field}\" row {i} has {} entries but the block sizes sum to {n_g}",
            r.len()
        ));
    }
    Ok(())
}

impl CcgJson {
    fn into_ccg(self) -> Result<Ccg, String> {
        if let Some((i, _)) = self.blocks.iter().enumerate().find(|(_, b)| b.size() == 0) {
            return Err(format!("\"blocks\"[{i}] has size 0"));
        }
        let n_g: usize = self.blocks.iter().map(Block::size).sum();
        if self.center.len() != self.dim {
            return Err(format!(
                "\"center\" has {} entries but \"dim\" is {}",
                self.center.len(),
                self.dim
            ));
        }
        check_rows("generators", &self.generators, self.dim, "\"dim\"", n_g)?;
        check_rows(
            "constraints",
            &self.constraints,
            self.offsets.len(),
            "the length of \"offsets\"",
            n_g,
        )?;
        let g = faer::Mat::from_fn(self.dim, n_g, |i, j| self.generators[i][j]);
        let a = faer::Mat::from_fn(self.offsets.len(), n_g, |i, j| self.constraints[i][j]);
        Ccg::new(
            g.as_ref(),
            &self.center,
            a.as_ref(),
            &self.offsets,
            &self.blocks,
        )
        .map_err(|e| e.to_string())
    }
}

/// Serializes as the JSON object
///
/// ```json
/// { "dim": n, "generators": [[..n_g..], ..n rows..], "center": [..n..],
///   "constraints": [[..n_g..], ..n_c rows..], "offsets": [..n_c..],
///   "blocks": [{ "kind": "linf" | "l2" | "l1" | "second_order_cone" | "non_negative",
///                "size": k }, ..] }
/// ```
///
/// with `G` and `A` row-major and `n_g` the sum of the block sizes. A round
/// trip is exact. Deserialization goes through [`Ccg::new`] and rejects
/// missing or unknown fields, wrong row counts or lengths and zero-sized
/// blocks with an error naming the field.
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// let disc = Ccg::ball_l2(&[1.0, 2.0], 0.5).unwrap();
/// let json = serde_json::to_string(&disc).unwrap();
/// assert_eq!(
///     json,
///     r#"{"dim":2,"generators":[[0.5,0.0],[0.0,0.5]],"center":[1.0,2.0],"constraints":[],"offsets":[],"blocks":[{"kind":"l2","size":2}]}"#
/// );
/// let back: Ccg = serde_json::from_str(&json).unwrap();
/// assert_eq!(back, disc);
///
/// let bad = r#"{"dim":2,"generators":[[0.5,0.0]],"center":[1.0,2.0],"constraints":[],"offsets":[],"blocks":[{"kind":"l2","size":2}]}"#;
/// let err = serde_json::from_str::<Ccg>(bad).unwrap_err();
/// assert!(err.to_string().contains("\"generators\" has 1 rows but \"dim\" is 2"));
/// ```
impl Serialize for Ccg {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        CcgJson {
            dim: self.dim(),
            generators: rows(self.g()),
            center: self.c().to_vec(),
            constraints: rows(self.a()),
            offsets: self.b().to_vec(),
            blocks: self.blocks().to_vec(),
        }
        .serialize(serializer)
    }
}

/// Deserializes the layout documented on the `Serialize` impl, through
/// [`Ccg::new`]; see there for the errors.
impl<'de> Deserialize<'de> for Ccg {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        CcgJson::deserialize(deserializer)?
            .into_ccg()
            .map_err(|msg| D::Error::custom(format!("invalid CCG: {msg}")))
    }
}
