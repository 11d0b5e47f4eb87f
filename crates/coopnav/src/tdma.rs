//! The TDMA schedule [RS, Sec. 2.5.1].

/// The vehicle (0-based) that broadcasts in slot `k ≥ 1`: the paper's
/// `i = mod(k − 1, N) + 1` in 1-based numbering.
///
/// # Examples
/// ```
/// // Four vehicles: slots 1, 2, 3, 4, 5 → vehicles 1, 2, 3, 4, 1 (0-based 0..3, 0).
/// let order: Vec<usize> = (1..=5).map(|k| coopnav::broadcaster(k, 4)).collect();
/// assert_eq!(order, vec![0, 1, 2, 3, 0]);
/// ```
pub fn broadcaster(k: u64, n_vehicles: usize) -> usize {
    let n = n_vehicles.max(1) as u64;
    (k.saturating_sub(1) % n) as usize
}
