//! Where a vehicle's slots come from in time: its own clock
//! ([`WallClock`]) or the world's published tick ([`LockStepClock`]).
//!
//! # Slots from the wall clock
//! Every process of a mission is given the same mission start `t₀` (UNIX
//! time in milliseconds, `--start-at`; `launch` picks it a few seconds
//! ahead and passes it to every process). Slot `k ≥ 1` is the interval
//! `[t₀ + (k − 1) Δt, t₀ + k Δt)` of the process's own clock, i.e. at time
//! `t ≥ t₀` the current slot is
//!
//! ```text
//! k(t) = ⌊(t − t₀) / Δt⌋ + 1
//! ```
//!
//! Within slot `k` (starting at `s_k = t₀ + (k − 1) Δt`):
//!
//! | until | what |
//! |---|---|
//! | `s_k + SENSE_FRACTION · Δt` | the vehicle waits for its sensor reading of slot `k` |
//! | `s_k + FRAME_FRACTION · Δt` | a receiver waits for the broadcaster's frame of slot `k` |
//! | `s_k + Δt` | the vehicle answers, settles, applies its input and reports |
//!
//! A vehicle that falls behind (a slow reduction) runs every slot in order
//! all the same: the windows of a slot already past are over at once, so it
//! runs them without readings or frames until it has caught up. Fewer
//! measurements and frames only make the set larger: the node's update with
//! nothing is the prediction, which contains the truth whenever the prior
//! did.
//!
//! # Clock offset
//! The processes' clocks may differ by up to the tolerance `τ`
//! ([`WallClock::tolerance_us`], `--clock-tolerance`, 50 ms by default,
//! below half a slot). What crosses a process boundary names the slot it
//! is of; a sensor reading also carries the time it was taken, stamped on
//! its producer's clock. A reading of slot `k` is used only if
//!
//! 1. it is in hand by `s_k + SENSE_FRACTION · Δt` on the vehicle's clock
//!    (later: dropped, the slot runs without it);
//! 2. its stamp is no more than `τ` ahead of the vehicle's clock when it
//!    arrived (further ahead: the producer's clock leads by more than `τ`,
//!    its slots are not the vehicle's; dropped);
//! 3. its stamp lies in `[s_k − τ, s_k + SENSE_FRACTION · Δt + τ]`
//!    ([`reading_in_window`]: taken in slot `k`'s sensing window, up to the
//!    tolerance; otherwise dropped).
//!
//! A reading that arrives early (of a later slot, or of slot `k` before
//! `s_k`) is kept for its slot and checked then, for up to four slots
//! ahead. A producer whose clock lags by more than `τ` shows as readings
//! that arrive late (dropped by rule 1 once the lag passes the sensing
//! window) or are stamped after the window (rule 3).
//!
//! A frame names its slot and the node takes it only in that slot: a
//! frame of slot `k` that arrives after `s_k + FRAME_FRACTION · Δt` is
//! dropped (the slot runs as if it were lost), one that arrives early is
//! held until its slot. A vehicle whose clock leads the broadcaster's by
//! more than the frame window never gets its frames in time; one whose
//! clock lags gets them early and holds them.
//!
//! Dropping is always sound (fewer measurements and frames only make the
//! set larger); using a reading taken at another time than its slot's
//! would not be (the vehicle has moved), which is why the stamp is checked.

use std::time::{Duration, Instant};

use crate::error::{Error, Result};

/// The part of a slot the vehicle waits for its sensor reading.
pub const SENSE_FRACTION: f64 = 0.25;
/// The part of a slot a receiver waits for the broadcaster's frame (the
/// broadcaster publishes it as soon as it has answered).
pub const FRAME_FRACTION: f64 = 0.5;
/// The clock-offset tolerance between the processes of a mission by
/// default `[µs]`.
pub const DEFAULT_TOLERANCE_US: i64 = 50_000;

/// A source of time: UNIX time in microseconds, and a way to wait for it.
pub trait TimeBase {
    /// Now, as UNIX time `[µs]`.
    fn now_us(&self) -> i64;
    /// Waits until UNIX time `t_us` (at once if it is past).
    ///
    /// # Errors
    /// [`Error::Stopped`] when a signal asks the process to stop.
    fn sleep_until(&self, t_us: i64) -> Result<()>;
}

/// The system clock (`SystemTime`), with waits that see a signal within
/// [`crate::stop::POLL`].
#[derive(Debug, Clone, Copy, Default)]
pub struct SystemTime;

/// Now, as UNIX time in microseconds (0 before 1970, saturated after 2262).
pub fn unix_now_us() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_micros()).unwrap_or(i64::MAX))
}

impl TimeBase for SystemTime {
    fn now_us(&self) -> i64 {
        unix_now_us()
    }
    fn sleep_until(&self, t_us: i64) -> Result<()> {
        loop {
            crate::stop::check()?;
            let left = t_us.saturating_sub(unix_now_us());
            if left <= 0 {
                return Ok(());
            }
            let left = Duration::from_micros(u64::try_from(left).unwrap_or(0));
            std::thread::sleep(left.min(crate::stop::POLL));
        }
    }
}

/// `Instant` of UNIX time `t_us` (the system clock), for waits on channels.
pub fn instant_of(t_us: i64) -> Instant {
    let now = Instant::now();
    let d = t_us.saturating_sub(unix_now_us());
    match u64::try_from(d) {
        Ok(ahead) => now + Duration::from_micros(ahead),
        Err(_) => now,
    }
}

/// One slot as a clock yields it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SlotTiming {
    /// The slot `k ≥ 1`.
    pub k: u64,
    /// Its start `s_k` on the vehicle's clock (UNIX `[µs]`); `None` in
    /// lock-step, where the slot starts when the world says so.
    pub start_us: Option<i64>,
    /// The end of the sensing window (`None`: wait as long as it takes).
    pub sense_by_us: Option<i64>,
    /// The end of the frame window (`None`: wait as long as it takes).
    pub frames_by_us: Option<i64>,
    /// The clock-offset tolerance `τ` `[µs]` (0 in lock-step).
    pub tolerance_us: i64,
}

/// Where the vehicle's slots come from in time.
pub trait SlotClock {
    /// Waits for slot `k` (the one after the last the vehicle ran) and
    /// returns its timing; `None` when the mission is over.
    ///
    /// # Errors
    /// [`Error::Stopped`] on a signal; a transport failure of a lock-step
    /// clock.
    fn next_slot(&mut self, k: u64) -> Result<Option<SlotTiming>>;
    /// Now on this clock (UNIX `[µs]`), to stamp what the vehicle sends.
    fn now_us(&self) -> i64 {
        unix_now_us()
    }
}

/// Slots from the wall clock: `k = ⌊(t − t₀)/Δt⌋ + 1` (see the module docs).
#[derive(Debug, Clone)]
pub struct WallClock<T: TimeBase> {
    /// The mission start `t₀` (UNIX `[µs]`).
    pub t0_us: i64,
    /// The slot length `Δt` `[µs]`.
    pub dt_us: i64,
    /// The last slot of the mission.
    pub steps: u64,
    /// The clock-offset tolerance `τ` `[µs]`.
    pub tolerance_us: i64,
    /// The time source.
    pub time: T,
}

impl<T: TimeBase> WallClock<T> {
    /// A clock for a mission starting at `t0_ms` (UNIX `[ms]`) with slots of
    /// `dt` seconds, `steps` slots and tolerance `tolerance_us`.
    ///
    /// # Errors
    /// [`Error::Args`] for a slot length that is not a positive number of
    /// microseconds, a negative tolerance or one of half a slot or more (a
    /// reading could then be taken for the neighbouring slot's).
    pub fn new(t0_ms: u64, dt: f64, steps: u64, tolerance_us: i64, time: T) -> Result<Self> {
        let dt_us = dt * 1e6;
        if !(1.0..1e15).contains(&dt_us) {
            return Err(Error::Args(format!("a slot of {dt} s cannot be clocked")));
        }
        let dt_us = dt_us.round() as i64;
        if tolerance_us < 0 || 2 * tolerance_us >= dt_us {
            return Err(Error::Args(format!(
                "`--clock-tolerance`: {} ms must be ≥ 0 and below half a slot ({} ms)",
                tolerance_us as f64 / 1000.0,
                dt_us as f64 / 2000.0
            )));
        }
        let t0_us = i64::try_from(t0_ms)
            .ok()
            .and_then(|ms| ms.checked_mul(1000))
            .ok_or_else(|| Error::Args(format!("`--start-at {t0_ms}`: out of range")))?;
        Ok(WallClock {
            t0_us,
            dt_us,
            steps,
            tolerance_us,
            time,
        })
    }

    /// The start `s_k = t₀ + (k − 1) Δt` of slot `k ≥ 1` (UNIX `[µs]`).
    pub fn start_of(&self, k: u64) -> i64 {
        let i = i64::try_from(k.saturating_sub(1)).unwrap_or(i64::MAX);
        self.t0_us.saturating_add(i.saturating_mul(self.dt_us))
    }

    /// The slot `k(t) = ⌊(t − t₀)/Δt⌋ + 1` at UNIX time `t_us` (0 before
    /// `t₀`).
    pub fn slot_at(&self, t_us: i64) -> u64 {
        if t_us < self.t0_us {
            return 0;
        }
        u64::try_from((t_us - self.t0_us) / self.dt_us)
            .unwrap_or(u64::MAX)
            .saturating_add(1)
    }

    /// The timing of slot `k`.
    pub fn timing(&self, k: u64) -> SlotTiming {
        let s = self.start_of(k);
        let at = |f: f64| s.saturating_add((f * self.dt_us as f64) as i64);
        SlotTiming {
            k,
            start_us: Some(s),
            sense_by_us: Some(at(SENSE_FRACTION)),
            frames_by_us: Some(at(FRAME_FRACTION)),
            tolerance_us: self.tolerance_us,
        }
    }
}

impl<T: TimeBase> SlotClock for WallClock<T> {
    fn next_slot(&mut self, k: u64) -> Result<Option<SlotTiming>> {
        if k == 0 || k > self.steps {
            return Ok(None);
        }
        // Early: wait for the slot's start. Late (behind the clock): run it
        // at once; its windows are over, so it runs without what they bring.
        self.time.sleep_until(self.start_of(k))?;
        Ok(Some(self.timing(k)))
    }
    fn now_us(&self) -> i64 {
        self.time.now_us()
    }
}

/// Slots from a published tick (the world's, in lock-step): slot `k`
/// starts when the tick says so, and the vehicle waits for its reading and
/// frames as long as it takes, so that a run is reproducible bit for bit.
pub struct LockStepClock<F: FnMut() -> Result<Option<u64>>> {
    tick: F,
}

impl<F: FnMut() -> Result<Option<u64>>> LockStepClock<F> {
    /// A clock whose ticks `tick` yields (`None`: the run is over).
    pub fn new(tick: F) -> Self {
        LockStepClock { tick }
    }
}

impl<F: FnMut() -> Result<Option<u64>>> SlotClock for LockStepClock<F> {
    fn next_slot(&mut self, k: u64) -> Result<Option<SlotTiming>> {
        let Some(t) = (self.tick)()? else {
            return Ok(None);
        };
        if t != k {
            return Err(Error::Protocol(format!(
                "the tick is of slot {t}, the vehicle's next slot is {k}"
            )));
        }
        Ok(Some(SlotTiming {
            k,
            start_us: None,
            sense_by_us: None,
            frames_by_us: None,
            tolerance_us: 0,
        }))
    }
}

/// Whether a reading of slot `timing.k` stamped `stamp_us` on its
/// producer's clock may be used: the stamp lies in
/// `[s_k − τ, sense_by + τ]` (see the module docs). In lock-step every
/// stamp is taken.
pub fn reading_in_window(timing: &SlotTiming, stamp_us: i64) -> bool {
    match (timing.start_us, timing.sense_by_us) {
        (Some(s), Some(by)) => {
            let tau = timing.tolerance_us;
            stamp_us >= s.saturating_sub(tau) && stamp_us <= by.saturating_add(tau)
        }
        _ => true,
    }
}

/// A time base under the test's control: `sleep_until` moves it forward
/// at once (never back). Clones share the time.
#[derive(Debug, Clone, Default)]
pub struct ManualTime(std::sync::Arc<std::sync::atomic::AtomicI64>);

impl ManualTime {
    /// A clock reading `t_us`.
    pub fn at(t_us: i64) -> ManualTime {
        ManualTime(std::sync::Arc::new(std::sync::atomic::AtomicI64::new(t_us)))
    }
    /// Moves the time to `t_us` if that is later.
    pub fn advance_to(&self, t_us: i64) {
        self.0.fetch_max(t_us, std::sync::atomic::Ordering::Relaxed);
    }
}

impl TimeBase for ManualTime {
    fn now_us(&self) -> i64 {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
    fn sleep_until(&self, t_us: i64) -> Result<()> {
        self.advance_to(t_us);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_follow_the_formula() {
        let time = ManualTime::at(0);
        let mut c = WallClock::new(10_000, 0.5, 3, 50_000, time.clone()).unwrap();
        assert_eq!(c.slot_at(9_999_999), 0);
        assert_eq!(c.slot_at(10_000_000), 1);
        assert_eq!(c.slot_at(10_499_999), 1);
        assert_eq!(c.slot_at(10_500_000), 2);
        let t = c.next_slot(2).unwrap().unwrap();
        assert_eq!(t.start_us, Some(10_500_000));
        assert_eq!(t.sense_by_us, Some(10_625_000));
        assert_eq!(t.frames_by_us, Some(10_750_000));
        // The clock waited for the start.
        assert_eq!(time.now_us(), 10_500_000);
        assert!(c.next_slot(4).unwrap().is_none());
        // The window: the start − τ to the sensing end + τ.
        assert!(reading_in_window(&t, 10_450_000));
        assert!(!reading_in_window(&t, 10_449_999));
        assert!(reading_in_window(&t, 10_675_000));
        assert!(!reading_in_window(&t, 10_675_001));
        assert!(WallClock::new(0, 0.5, 3, 250_000, ManualTime::at(0)).is_err());
        assert!(WallClock::new(0, f64::NAN, 3, 0, ManualTime::at(0)).is_err());
    }

    #[test]
    fn lock_step_follows_the_tick() {
        let mut ticks = vec![Some(1), Some(3)].into_iter();
        let mut c = LockStepClock::new(move || Ok(ticks.next().flatten()));
        let t = c.next_slot(1).unwrap().unwrap();
        assert_eq!(t.sense_by_us, None);
        assert!(reading_in_window(&t, i64::MIN));
        assert!(c.next_slot(2).is_err());
        assert!(c.next_slot(3).unwrap().is_none());
    }
}
