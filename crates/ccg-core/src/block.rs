//! Generator blocks: the sets `C_j` of [RS, Def. 1].

use crate::rounding::{add_up, max_abs_up, norm2_up};

/// One factor `C_j` of the generator set `C_1 × … × C_p`.
///
/// The number is the block's size `k` (its number of generator columns).
///
/// | block | set (dimension `k`) | support function `σ_{C}(y)` |
/// |---|---|---|
/// | [`Linf`](Block::Linf) | `‖ξ‖_∞ ≤ 1` (constrained-zonotope generators) | `‖y‖₁` |
/// | [`L2`](Block::L2) | `‖ξ‖₂ ≤ 1` (ellipsoids, discs) | `‖y‖₂` |
/// | [`L1`](Block::L1) | `‖ξ‖₁ ≤ 1` (cross-polytopes) | `‖y‖_∞` |
/// | [`SecondOrderCone`](Block::SecondOrderCone) | `‖ξ_{2..k}‖₂ ≤ ξ_1` | `0` if `−y` in the cone, else `+∞` |
/// | [`NonNegative`](Block::NonNegative) | `ξ ≥ 0` (half-space slacks) | `0` if `y ≤ 0`, else `+∞` |
///
/// Adjacent `Linf` (and adjacent `NonNegative`) blocks are merged, because
/// `B_∞^k × B_∞^m = B_∞^{k+m}`; `L2`, `L1` and cone blocks never merge
/// (`B₂^k × B₂^m ≠ B₂^{k+m}`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "kind", content = "size", rename_all = "snake_case")
)]
pub enum Block {
    /// Unit ℓ∞ ball (a box) of the given size.
    Linf(usize),
    /// Unit ℓ2 ball of the given size.
    L2(usize),
    /// Unit ℓ1 ball of the given size.
    L1(usize),
    /// Second-order cone `{(t, x) : ‖x‖₂ ≤ t}` of the given size (`t` first).
    SecondOrderCone(usize),
    /// Non-negative orthant of the given size.
    NonNegative(usize),
}

impl Block {
    /// Number of generator columns in the block.
    pub fn size(&self) -> usize {
        match *self {
            Block::Linf(k)
            | Block::L2(k)
            | Block::L1(k)
            | Block::SecondOrderCone(k)
            | Block::NonNegative(k) => k,
        }
    }

    /// Whether the block is a unit norm ball (bounded); cones are not.
    pub fn is_ball(&self) -> bool {
        matches!(self, Block::Linf(_) | Block::L2(_) | Block::L1(_))
    }

    /// The same kind of block with another size.
    pub(crate) fn with_size(&self, k: usize) -> Block {
        match self {
            Block::Linf(_) => Block::Linf(k),
            Block::L2(_) => Block::L2(k),
            Block::L1(_) => Block::L1(k),
            Block::SecondOrderCone(_) => Block::SecondOrderCone(k),
            Block::NonNegative(_) => Block::NonNegative(k),
        }
    }

    /// Support function `σ_C(y) = sup_{ξ ∈ C} yᵀξ` of the block, rounded upward.
    ///
    /// For the balls this is the dual norm; for the cones it is `0` on the polar
    /// cone and `+∞` elsewhere (no tolerance: a cone residual that is positive by
    /// any amount makes the bound infinite, which is sound).
    ///
    /// # Soundness
    /// An upper bound of `σ_C(y)` for the given `y`, at every magnitude: sums
    /// are accumulated upward, the Euclidean norm is taken on entries scaled
    /// by a power of two (so squares neither underflow nor overflow) and
    /// rounded up, and a NaN entry gives `+∞` (see `rounding` for the error
    /// model). The caller accounts for any error in `y` itself.
    pub fn support(&self, y: &[f64]) -> f64 {
        match self {
            Block::Linf(_) => {
                if y.iter().any(|v| v.is_nan()) {
                    return f64::INFINITY;
                }
                y.iter().fold(0.0, |acc, v| add_up(acc, v.abs()))
            }
            Block::L2(_) => norm2_up(y),
            Block::L1(_) => max_abs_up(y),
            Block::NonNegative(_) => {
                if y.iter().all(|&v| v <= 0.0) {
                    0.0
                } else {
                    f64::INFINITY
                }
            }
            Block::SecondOrderCone(_) => {
                // −y ∈ SOC  ⇔  −y_1 ≥ ‖y_{2..}‖₂.
                let (head, tail) = match y.split_first() {
                    Some(split) => split,
                    None => return 0.0,
                };
                if -*head >= norm2_up(tail) {
                    0.0
                } else {
                    f64::INFINITY
                }
            }
        }
    }
}

/// Appends `block` to `blocks`, merging it into the last block when both are
/// `Linf` or both are `NonNegative` (exact: the product of such blocks is again
/// one such block). Zero-sized blocks are dropped.
pub(crate) fn push_block(blocks: &mut Vec<Block>, block: Block) {
    if block.size() == 0 {
        return;
    }
    if let Some(last) = blocks.last_mut() {
        match (*last, block) {
            (Block::Linf(a), Block::Linf(b)) => {
                *last = Block::Linf(a + b);
                return;
            }
            (Block::NonNegative(a), Block::NonNegative(b)) => {
                *last = Block::NonNegative(a + b);
                return;
            }
            _ => {}
        }
    }
    blocks.push(block);
}

/// Concatenates two block lists (with merging at the seam).
pub(crate) fn concat_blocks(first: &[Block], second: &[Block]) -> Vec<Block> {
    let mut out = Vec::with_capacity(first.len() + second.len());
    for &b in first.iter().chain(second) {
        push_block(&mut out, b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_blocks_merge_but_balls_do_not() {
        let v = concat_blocks(
            &[Block::Linf(2), Block::L2(2)],
            &[Block::L2(2), Block::Linf(1)],
        );
        assert_eq!(
            v,
            vec![Block::Linf(2), Block::L2(2), Block::L2(2), Block::Linf(1)]
        );
        let w = concat_blocks(&[Block::Linf(2)], &[Block::Linf(3)]);
        assert_eq!(w, vec![Block::Linf(5)]);
    }

    #[test]
    fn dual_norms() {
        let y = [3.0, -4.0];
        assert!((Block::Linf(2).support(&y) - 7.0).abs() < 1e-12);
        assert!((Block::L2(2).support(&y) - 5.0).abs() < 1e-12);
        assert!((Block::L1(2).support(&y) - 4.0).abs() < 1e-12);
        assert!(Block::L2(2).support(&y) >= 5.0);
        assert_eq!(Block::NonNegative(2).support(&[-1.0, 0.0]), 0.0);
        assert_eq!(Block::NonNegative(2).support(&[-1.0, 1e-30]), f64::INFINITY);
        assert_eq!(Block::SecondOrderCone(3).support(&[-5.1, 3.0, 4.0]), 0.0);
        assert_eq!(
            Block::SecondOrderCone(3).support(&[-4.9, 3.0, 4.0]),
            f64::INFINITY
        );
    }
}
