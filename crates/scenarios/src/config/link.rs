//! The `[link]` section: how the TOML file describes the radio or acoustic
//! link between the vehicles, the harness's [`Link`] it gives, and the
//! synchronization mode it implies.

use coopnav_sim::{GilbertElliott, Link, Loss};
use serde::{Deserialize, Serialize};

use super::validate::finite_pos;
use crate::error::{Result, ScenarioError};

/// How the TDMA broadcasts reach the receivers (`[link]`, optional; default:
/// a perfect link and the paper's mode). Every receiver draws its own
/// outcomes, per frame, from the harness's link generator.
///
/// ```toml
/// [link]
/// loss = 0.2            # each frame lost independently with probability 0.2
/// corrupt = 0.01        # a delivered frame has one byte flipped
/// late = 0.0            # a delivered frame arrives one slot late
/// mode = "tolerant"     # "paper" or "tolerant" (default: paper iff the link is perfect)
/// rate_limit = 0.05     # [m/s per slot], tolerant mode, when fleet.max_speed_change = inf
/// # bursts = { good_to_bad = 0.05, bad_to_good = 0.3, loss_good = 0.0, loss_bad = 0.8 }
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSection {
    /// Probability that a frame is lost, independently per frame and receiver.
    #[serde(default)]
    pub loss: f64,
    /// Bursty loss (Gilbert–Elliott) instead of independent loss.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bursts: Option<BurstSection>,
    /// Probability that a delivered frame has one byte flipped (the receiver
    /// rejects it by its checksum).
    #[serde(default)]
    pub corrupt: f64,
    /// Probability that a frame arrives one slot late instead of on time (the
    /// receiver rejects it as stale).
    #[serde(default)]
    pub late: f64,
    /// Synchronization mode (default: `paper` on a perfect link, `tolerant`
    /// otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<LinkMode>,
    /// Rate limit `[m/s per slot]` of the loss-tolerant mode when
    /// `fleet.max_speed_change` is infinite (default
    /// [`coopnav::DEFAULT_RATE_LIMIT`]); ignored otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_limit: Option<f64>,
}

/// The two-state Gilbert–Elliott channel of `link.bursts` (probabilities per
/// frame and receiver).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BurstSection {
    /// Probability of going from the good to the bad state.
    pub good_to_bad: f64,
    /// Probability of going from the bad to the good state.
    pub bad_to_good: f64,
    /// Loss probability in the good state.
    pub loss_good: f64,
    /// Loss probability in the bad state.
    pub loss_bad: f64,
}

/// How the nodes keep their controllers synchronized (`link.mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinkMode {
    /// The paper's mode: lossless links assumed (and checked by the frame
    /// digest; a broken assumption is reported, the sets are then no longer
    /// guaranteed).
    Paper,
    /// The loss-tolerant mode: sound under any loss pattern
    /// ([`coopnav::FleetConfig::loss_tolerant`]).
    Tolerant,
}

impl LinkSection {
    /// Independent loss with probability `p` (`scenarios run --loss P`): the
    /// loss-tolerant mode when `p > 0`, the default mode otherwise.
    pub fn independent(p: f64) -> LinkSection {
        LinkSection {
            loss: p,
            mode: (p > 0.0).then_some(LinkMode::Tolerant),
            ..LinkSection::default()
        }
    }

    /// Replaces the file's loss by independent loss with probability `p`
    /// per frame and receiver (`--loss P` of `scenarios run` and
    /// `coopnav-zenoh launch`, the loss axis of a campaign): `bursts` are
    /// dropped, `p > 0` runs the loss-tolerant mode and `p = 0` keeps the
    /// file's mode (the paper's, on an otherwise perfect link).
    ///
    /// # Errors
    /// [`ScenarioError::Config`] for `link.loss` unless `p ∈ [0, 1]`
    /// (nothing is changed then).
    pub fn set_loss(&mut self, p: f64) -> Result<()> {
        probability("link.loss", p)?;
        self.loss = p;
        self.bursts = None;
        if p > 0.0 {
            self.mode = Some(LinkMode::Tolerant);
        }
        Ok(())
    }

    /// The harness's link model.
    pub fn link(&self) -> Link {
        Link {
            loss: match self.bursts {
                Some(b) => Loss::Bursts(GilbertElliott {
                    good_to_bad: b.good_to_bad,
                    bad_to_good: b.bad_to_good,
                    loss_good: b.loss_good,
                    loss_bad: b.loss_bad,
                }),
                None if self.loss > 0.0 => Loss::Independent(self.loss),
                None => Loss::None,
            },
            corrupt: self.corrupt,
            late: self.late,
        }
    }

    /// Whether this is the default section (omitted when written back).
    pub fn is_default(&self) -> bool {
        *self == LinkSection::default()
    }

    /// Whether every frame arrives intact and on time.
    pub fn is_perfect(&self) -> bool {
        self.link().is_perfect()
    }

    /// The mode used: `mode`, or `paper` on a perfect link and `tolerant`
    /// otherwise.
    pub fn resolved_mode(&self) -> LinkMode {
        self.mode.unwrap_or(if self.is_perfect() {
            LinkMode::Paper
        } else {
            LinkMode::Tolerant
        })
    }

    /// Whether the run uses the loss-tolerant mode.
    pub fn tolerant(&self) -> bool {
        self.resolved_mode() == LinkMode::Tolerant
    }

    /// A one-line description (`perfect`, `independent loss p = 0.2, …`).
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        match self.bursts {
            Some(b) => parts.push(format!(
                "bursty loss (Gilbert–Elliott: good→bad {}, bad→good {}, loss {} / {})",
                b.good_to_bad, b.bad_to_good, b.loss_good, b.loss_bad
            )),
            None if self.loss > 0.0 => parts.push(format!("independent loss p = {}", self.loss)),
            None => {}
        }
        if self.corrupt > 0.0 {
            parts.push(format!("corruption {}", self.corrupt));
        }
        if self.late > 0.0 {
            parts.push(format!("late delivery {}", self.late));
        }
        if parts.is_empty() {
            "perfect".into()
        } else {
            parts.join(", ")
        }
    }

    /// Checks every value; errors name the field (`link.loss`,
    /// `link.bursts.loss_bad`, …).
    ///
    /// # Errors
    /// [`ScenarioError::Config`] for the first invalid field.
    pub fn validate(&self) -> Result<()> {
        probability("link.loss", self.loss)?;
        probability("link.corrupt", self.corrupt)?;
        probability("link.late", self.late)?;
        if let Some(b) = &self.bursts {
            if self.loss > 0.0 {
                return Err(ScenarioError::config(
                    "link.bursts",
                    "give either link.loss (independent) or link.bursts (Gilbert–Elliott), not both",
                ));
            }
            for (f, v) in [
                ("link.bursts.good_to_bad", b.good_to_bad),
                ("link.bursts.bad_to_good", b.bad_to_good),
                ("link.bursts.loss_good", b.loss_good),
                ("link.bursts.loss_bad", b.loss_bad),
            ] {
                probability(f, v)?;
            }
        }
        if let Some(r) = self.rate_limit {
            finite_pos("link.rate_limit", r)?;
        }
        Ok(())
    }
}

fn probability(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(ScenarioError::config(
            field,
            format!("must be a probability in [0, 1], got {v}"),
        ))
    }
}
