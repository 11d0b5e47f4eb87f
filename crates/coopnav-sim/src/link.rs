//! The links from the broadcasters to each receiver: which frames are
//! lost ([`Loss`], independent or in Gilbert–Elliott bursts), corrupted or
//! delivered late ([`Link`]), and the draw of one frame's outcome.

use rand::RngExt;
use rand::rngs::StdRng;

/// Bursty loss: the two-state Gilbert–Elliott channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GilbertElliott {
    /// Probability per slot of going from the good to the bad state.
    pub good_to_bad: f64,
    /// Probability per slot of going from the bad to the good state.
    pub bad_to_good: f64,
    /// Loss probability in the good state.
    pub loss_good: f64,
    /// Loss probability in the bad state.
    pub loss_bad: f64,
}

/// Which frames are lost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Loss {
    /// None.
    #[default]
    None,
    /// Each frame independently with probability `p`.
    Independent(f64),
    /// In bursts.
    Bursts(GilbertElliott),
}

/// The link from every broadcaster to one receiver (each receiver draws its
/// own outcomes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Link {
    /// Loss.
    pub loss: Loss,
    /// Probability that a delivered frame has one byte flipped.
    pub corrupt: f64,
    /// Probability that a delivered frame arrives one slot late instead.
    pub late: f64,
}

impl Link {
    /// Independent loss with probability `p`.
    pub fn lossy(p: f64) -> Link {
        Link {
            loss: Loss::Independent(p),
            ..Link::default()
        }
    }
    /// Whether frames can fail to arrive intact and on time.
    pub fn is_perfect(&self) -> bool {
        matches!(self.loss, Loss::None | Loss::Independent(0.0))
            && self.corrupt == 0.0
            && self.late == 0.0
    }
}

/// What a receiver's link did with one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// Delivered in its slot, unchanged.
    OnTime,
    /// Not delivered.
    Lost,
    /// Delivered in its slot with byte `at % len` XOR-ed with `mask` (≠ 0).
    Corrupted(usize, u8),
    /// Delivered one slot late (and rejected there as stale).
    Late,
}

impl Link {
    /// What this link does with one frame to a receiver whose burst state
    /// is `bad` (updated here under [`Loss::Bursts`]), drawn from `rng` in
    /// a fixed order: loss, then late delivery, then corruption. The fleet
    /// harness draws every receiver's outcome of a slot with it from the link
    /// generator (`seed ^` [`LINK_SALT`](super::LINK_SALT)), in receiver
    /// order; a process that plays the radio channel for real nodes draws the
    /// same way to reproduce a run.
    pub fn draw(&self, bad: &mut bool, rng: &mut StdRng) -> Delivery {
        let lost = match self.loss {
            Loss::None => false,
            Loss::Independent(p) => p > 0.0 && rng.random_bool(p.clamp(0.0, 1.0)),
            Loss::Bursts(ge) => {
                let flip = if *bad { ge.bad_to_good } else { ge.good_to_bad };
                if rng.random_bool(flip.clamp(0.0, 1.0)) {
                    *bad = !*bad;
                }
                let p = if *bad { ge.loss_bad } else { ge.loss_good };
                rng.random_bool(p.clamp(0.0, 1.0))
            }
        };
        if lost {
            return Delivery::Lost;
        }
        if self.late > 0.0 && rng.random_bool(self.late.clamp(0.0, 1.0)) {
            return Delivery::Late;
        }
        if self.corrupt > 0.0 && rng.random_bool(self.corrupt.clamp(0.0, 1.0)) {
            let at = rng.random_range(0..usize::MAX);
            let mask = rng.random_range(1..=255u8);
            return Delivery::Corrupted(at, mask);
        }
        Delivery::OnTime
    }
}
