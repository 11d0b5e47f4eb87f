//! The links from the broadcasters to each receiver: which frames are
//! lost ([`Loss`], independent or in Gilbert–Elliott bursts), corrupted or
//! delivered late ([`Link`]), the draw of one frame's verdict
//! ([`Delivery`]) and what a verdict does to a frame's bytes
//! ([`Delivery::apply`]).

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

/// What reaches a receiver of one frame under a [`Delivery`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Arrival {
    /// These bytes, in the frame's own slot.
    Now(Vec<u8>),
    /// These bytes, in the next slot (before that slot's own frame).
    NextSlot(Vec<u8>),
    /// Nothing.
    Never,
}

impl Delivery {
    /// The verdict as it applies to a receiver of observer `observer`: the
    /// shadow observers (`observer ≥ 1`) run no late-frame queue, so a frame
    /// drawn [`Delivery::Late`] is lost to them; the driving observer gets the
    /// verdict as drawn.
    pub fn for_observer(self, observer: usize) -> Delivery {
        match self {
            Delivery::Late if observer > 0 => Delivery::Lost,
            other => other,
        }
    }

    /// What this verdict does to `frame`: the one place where a delivery
    /// meets a frame's bytes, for every driver (in-memory or a vehicle
    /// process receiving frames itself). A corrupted frame has byte
    /// `at % len` XOR-ed with `mask` (an empty frame arrives unchanged).
    pub fn apply(self, frame: &[u8]) -> Arrival {
        match self {
            Delivery::OnTime => Arrival::Now(frame.to_vec()),
            Delivery::Lost => Arrival::Never,
            Delivery::Corrupted(at, mask) => {
                let mut bytes = frame.to_vec();
                if !bytes.is_empty() {
                    let idx = at % bytes.len();
                    bytes[idx] ^= mask;
                }
                Arrival::Now(bytes)
            }
            Delivery::Late => Arrival::NextSlot(frame.to_vec()),
        }
    }
}

impl Link {
    /// What this link does with one frame to a receiver whose burst state
    /// is `bad` (updated here under [`Loss::Bursts`]), drawn from `rng` in
    /// a fixed order: loss, then late delivery, then corruption. The
    /// [`World`](crate::World) draws every receiver's verdict of a slot with
    /// it from the link generator (`seed ^` [`LINK_SALT`](crate::LINK_SALT)),
    /// in receiver order.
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
