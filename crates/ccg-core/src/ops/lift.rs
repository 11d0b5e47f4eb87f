//! Lifting a set into a higher-dimensional space (projection is
//! [`Ccg::project`]).

use faer::Mat;

use crate::block::Block;
use crate::ccg::Ccg;
use crate::error::{CcgError, Result};

/// Checks that `coords` are `dim(Z)` distinct coordinates below `n`.
fn check_coords(op: &'static str, set: &Ccg, n: usize, coords: &[usize]) -> Result<()> {
    if coords.len() != set.dim() {
        return Err(CcgError::DimensionMismatch {
            op,
            expected: set.dim(),
            found: coords.len(),
        });
    }
    let mut seen = vec![false; n];
    for &k in coords {
        if k >= n || seen[k] {
            return Err(CcgError::InvalidArgument {
                op,
                reason: format!("coordinate {k} is out of range for dimension {n} or repeated"),
            });
        }
        seen[k] = true;
    }
    Ok(())
}

impl Ccg {
    /// The set placed in the coordinates `coords` of `ℝⁿ`, the others fixed
    /// at 0: `{x ∈ ℝⁿ : x_coords ∈ Z, x_rest = 0}` (the selector map `E`,
    /// `EZ`). Exact; no solve. [`Ccg::project`] onto `coords` undoes it.
    ///
    /// # Comparison
    /// CORA's `projectHighDim`. CORA's `lift` (new coordinates unbounded) is
    /// [`Ccg::lift_unbounded`].
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] unless `coords` has `dim(Z)` entries;
    /// [`CcgError::InvalidArgument`] for a coordinate `≥ n` or repeated.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// let disc = Ccg::ball_l2(&[1.0, 2.0], 1.0).unwrap();
    /// let lifted = disc.lift(3, &[2, 0]).unwrap();
    /// assert_eq!(lifted.dim(), 3);
    /// assert!((lifted.support(&[0.0, 0.0, 1.0]).unwrap().upper - 2.0).abs() < 1e-9);
    /// assert_eq!(lifted.project(&[2, 0]).unwrap(), disc);
    /// ```
    pub fn lift(&self, n: usize, coords: &[usize]) -> Result<Ccg> {
        check_coords("lift", self, n, coords)?;
        let mut g = Mat::zeros(n, self.n_generators());
        let mut c = vec![0.0; n];
        for (i, &k) in coords.iter().enumerate() {
            c[k] = self.c()[i];
            for j in 0..self.n_generators() {
                g[(k, j)] = self.g()[(i, j)];
            }
        }
        Ccg::new(g.as_ref(), &c, self.a(), self.b(), self.blocks())
    }

    /// The set placed in the coordinates `coords` of `ℝⁿ`, the others free:
    /// `{x ∈ ℝⁿ : x_coords ∈ Z}` (the cylinder over `Z`). Each free
    /// coordinate is the difference of two orthant generators, so the result
    /// is an unbounded CCG. Exact; no solve.
    ///
    /// # Comparison
    /// CORA's `lift`, which its constrained zonotopes cannot represent (they
    /// are bounded, so CORA raises an error unless no coordinate is new).
    ///
    /// # Errors
    /// As [`Ccg::lift`].
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// let disc = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
    /// let cylinder = disc.lift_unbounded(3, &[0, 1]).unwrap();
    /// assert!(cylinder.support(&[0.0, 0.0, 1.0]).unwrap().upper.is_infinite());
    /// assert!(cylinder.support(&[1.0, 0.0, 0.0]).unwrap().upper < 1.0 + 1e-6);
    /// ```
    pub fn lift_unbounded(&self, n: usize, coords: &[usize]) -> Result<Ccg> {
        let placed = self.lift(n, coords)?;
        let free: Vec<usize> = (0..n).filter(|k| !coords.contains(k)).collect();
        if free.is_empty() {
            return Ok(placed);
        }
        let g = Mat::from_fn(n, 2 * free.len(), |i, j| {
            let k = free[j / 2];
            if i == k {
                if j % 2 == 0 { 1.0 } else { -1.0 }
            } else {
                0.0
            }
        });
        let cylinder = Ccg::new(
            g.as_ref(),
            &vec![0.0; n],
            Mat::zeros(0, 2 * free.len()).as_ref(),
            &[],
            &[Block::NonNegative(2 * free.len())],
        )?;
        placed.minkowski_sum(&cylinder)
    }
}
