//! The clocked vehicle over Zenoh: its sensors on
//! `coopnav/<fleet>/sensor/<vehicle>`, its actuators on
//! `coopnav/<fleet>/command/<vehicle>` (layouts in [`super::sensing`]), its
//! frames on the fleet's frame keys, and the run on its own clock
//! ([`run_clocked`]).

use std::sync::{Arc, Mutex, mpsc};

use coopnav::{FleetConfig, JoinPrior, Node};
use zenoh::{Session, Wait};

use super::clock::{SystemTime, WallClock, instant_of, unix_now_us};
use super::clocked::{Clocked, FrameRx, Outbound, SlotFrames};
use super::link::{Start, ZenohVehicleLink};
use super::sensing::{ActuatorCommand, ActuatorSink, SensorReading, SensorSource};
use super::{VehicleOptions, drive};
use crate::control::{self, ControlOut, Opener, Stream};
use crate::error::{Error, Result};
use crate::keys;
use crate::pki::Member;
use crate::transport::Received;

/// When the clocked vehicle runs: the mission start and the tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClockOptions {
    /// The mission start `t₀` (UNIX `[ms]`, `--start-at`).
    pub start_at_ms: u64,
    /// The clock-offset tolerance `τ` `[µs]` (`--clock-tolerance`).
    pub tolerance_us: i64,
    /// The mission's last slot.
    pub steps: u64,
}

/// A vehicle's sensors on `coopnav/<fleet>/sensor/<vehicle>`: sealed
/// readings ([`super::sensing::SensorReading`]), stamped with their arrival
/// on Zenoh's thread and opened here.
pub struct ZenohSensors {
    rx: mpsc::Receiver<(i64, Vec<u8>)>,
    opener: Opener,
    _sub: zenoh::pubsub::Subscriber<()>,
    /// Readings dropped because they do not verify or decode.
    pub rejected: u64,
}

impl ZenohSensors {
    /// Subscribes `vehicle`'s sensor key of `fleet` on `session`; `opener`
    /// opens what the world's role sealed for the vehicle.
    ///
    /// # Errors
    /// [`Error::Zenoh`].
    pub fn subscribe(
        session: &Session,
        fleet: u64,
        vehicle: usize,
        opener: Opener,
    ) -> Result<ZenohSensors> {
        let (tx, rx) = mpsc::channel();
        let tx = Mutex::new(tx);
        let sub = session
            .declare_subscriber(keys::sensor(fleet, vehicle))
            .callback(move |sample| {
                let at = unix_now_us();
                if let Ok(tx) = tx.lock() {
                    // The receiver has gone: the vehicle is leaving.
                    let _ = tx.send((at, sample.payload().to_bytes().into_owned()));
                }
            })
            .wait()
            .map_err(Error::zenoh)?;
        Ok(ZenohSensors {
            rx,
            opener,
            _sub: sub,
            rejected: 0,
        })
    }
}

impl SensorSource for ZenohSensors {
    fn poll(&mut self, until_us: Option<i64>) -> Result<Option<(i64, SensorReading)>> {
        loop {
            crate::stop::check()?;
            let wait = until_us
                .map_or(crate::stop::POLL, |u| {
                    instant_of(u).saturating_duration_since(std::time::Instant::now())
                })
                .min(crate::stop::POLL);
            match self.rx.recv_timeout(wait) {
                Ok((at, bytes)) => {
                    let reading = self
                        .opener
                        .open(Stream::Sense, Member::World, &bytes)
                        .and_then(|body| SensorReading::decode(body).ok());
                    match reading {
                        Some(r) => return Ok(Some((at, r))),
                        None => self.rejected += 1,
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if until_us.is_some_and(|u| unix_now_us() >= u) {
                        return Ok(None);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Zenoh("sensor subscriber closed".into()));
                }
            }
        }
    }
}

/// A vehicle's actuators on `coopnav/<fleet>/command/<vehicle>`: sealed
/// commands ([`super::sensing::ActuatorCommand`]) for the world's role.
pub struct ZenohActuators {
    out: Arc<ControlOut>,
    key: String,
}

impl ZenohActuators {
    /// Commands of `vehicle` of `fleet`, sealed by `out`.
    pub fn new(out: Arc<ControlOut>, fleet: u64, vehicle: usize) -> ZenohActuators {
        ZenohActuators {
            out,
            key: keys::command(fleet, vehicle),
        }
    }
}

impl ActuatorSink for ZenohActuators {
    fn apply(&mut self, command: ActuatorCommand) -> Result<()> {
        self.out.send(
            &self.key,
            Stream::Input,
            Some(Member::World),
            &command.encode()?,
        )?;
        Ok(())
    }
}

/// Frames from a Zenoh subscription, waited for on the system clock.
pub struct ZenohFrameRx(pub mpsc::Receiver<Received>);

impl FrameRx for ZenohFrameRx {
    fn recv(&mut self, until_us: Option<i64>) -> Result<Option<(Option<usize>, Vec<u8>)>> {
        let take = |f: Received| Some((keys::vehicle_of(&f.key), f.bytes));
        let Some(until) = until_us else {
            return Ok(self.0.try_recv().ok().and_then(take));
        };
        loop {
            crate::stop::check()?;
            let wait = instant_of(until)
                .saturating_duration_since(std::time::Instant::now())
                .min(crate::stop::POLL);
            match self.0.recv_timeout(wait) {
                Ok(f) => return Ok(take(f)),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if unix_now_us() >= until {
                        return Ok(None);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Zenoh("frame subscriber closed".into()));
                }
            }
        }
    }
}

/// A clocked vehicle's sensors, actuators and frames on `link`.
///
/// # Errors
/// [`Error::Zenoh`]; [`Error::Protocol`] when the link was not opened for a
/// clock, or asked twice.
fn clocked_io(link: &mut ZenohVehicleLink) -> Result<(ZenohSensors, ZenohActuators, ZenohFrameRx)> {
    let frames = link
        .clocked_frames
        .take()
        .ok_or_else(|| Error::Protocol("the link has no clocked frames".into()))?;
    let auth = control::control_auth(&link.opts.credentials, link.fleet);
    let opener = Opener::new(auth, Member::Vehicle(link.vehicle));
    let sensors = ZenohSensors::subscribe(&link.session, link.fleet, link.vehicle, opener)?;
    let actuators = ZenohActuators::new(Arc::clone(&link.out), link.fleet, link.vehicle);
    Ok((sensors, actuators, ZenohFrameRx(frames)))
}

impl Outbound for ZenohVehicleLink {
    fn ended(&mut self) -> Result<bool> {
        self.poll_end()
    }
}

/// Runs vehicle `id` on its own clock (`clock`): from slot 1 if it is up
/// before the mission starts (the tolerance after `t₀` included), else by
/// joining the running fleet with the prior the world sends it (the state
/// file may tighten it, as in [`super::run_vehicle`]). The driving
/// observer only: a run with shadow observers is lock-step.
///
/// # Errors
/// As [`super::run_vehicle`]; [`Error::Args`] for shadow observers or a
/// bad clock.
pub(super) fn run_clocked(
    id: usize,
    configs: Vec<FleetConfig>,
    opts: VehicleOptions,
    clock_opts: ClockOptions,
    saved: Option<super::VehicleState>,
) -> Result<u64> {
    let [config] = <[FleetConfig; 1]>::try_from(configs.clone()).map_err(|_| {
        Error::Args(
            "`--start-at`: a clocked vehicle runs the driving observer only (no shadow variants)"
                .into(),
        )
    })?;
    let credentials = opts.credentials.clone();
    let steps = clock_opts.steps;
    let clock = WallClock::new(
        clock_opts.start_at_ms,
        config.dt,
        steps,
        clock_opts.tolerance_us,
        SystemTime,
    )?;
    let launch = opts.launch.clone();
    let mut node = Node::new(id, config.clone(), &credentials)?;
    let mut link = ZenohVehicleLink::connect(id, &configs, opts)?;
    let io = clocked_io(&mut link);
    let (sensors, actuators, frames_rx) = match io {
        Ok(io) => io,
        Err(e) => {
            link.close()?;
            return Err(e);
        }
    };
    let on_time = unix_now_us() <= clock.start_of(1).saturating_add(clock.tolerance_us);
    let first_k = if on_time {
        // Up in time: hello until the mission starts.
        match link.greet_until(clock.start_of(1)) {
            Ok(true) => 1,
            Ok(false) => {
                link.close()?;
                return Ok(0);
            }
            Err(e) => return leave(link, e),
        }
    } else {
        let join = |prior: &JoinPrior| Node::join(id, config.clone(), &credentials, prior);
        match link.wait_start() {
            Ok(Start::Join(prior)) => {
                node = join(&prior)?;
                prior.k + 1
            }
            Ok(Start::Rejoin(prior)) => {
                let refined = saved.as_ref().and_then(|s| s.refine(&prior, &config));
                crate::err!(
                    "vehicle {id}: joins at slot {} by its clock{}",
                    prior.k + 1,
                    if refined.is_some() {
                        ", the world's prior tightened by its state file"
                    } else {
                        ""
                    }
                );
                node = join(refined.as_ref().unwrap_or(&prior))?;
                prior.k + 1
            }
            Ok(Start::Fresh) => 1,
            Ok(Start::End) => {
                link.close()?;
                return Ok(0);
            }
            Err(e) => return leave(link, e),
        }
    };
    let frames = SlotFrames::new(config, &credentials, id, frames_rx);
    let mut clocked = Clocked::new(id, first_k, launch, clock, sensors, actuators, frames, link);
    let driven = drive(std::slice::from_mut(&mut node), &mut clocked);
    let (stats, ended) = (clocked.stats, clocked.ended);
    let mut link = clocked.out;
    crate::err!(
        "vehicle {id}: {} slots by its clock: {} with a reading, {} without; {} readings of another slot, {} stamped outside the tolerance; {} broadcaster frames missed",
        stats.slots,
        stats.readings,
        stats.without_reading,
        stats.wrong_slot,
        stats.out_of_window,
        stats.frames_missed
    );
    let slots = match &driven {
        Ok(slots) => *slots,
        Err(Error::Stopped(_)) => 0,
        Err(_) => {
            link.close()?;
            return driven;
        }
    };
    // The last slot by the clock: the world's end message follows once it
    // has checked the sets (a bye before it would count as leaving).
    if driven.is_ok() && !ended {
        match link.wait_end() {
            Ok(()) => {}
            Err(Error::Stopped(_)) => {}
            Err(e) => {
                link.close()?;
                return Err(e);
            }
        }
    }
    link.bye(slots)?;
    std::thread::sleep(std::time::Duration::from_millis(100));
    link.close()?;
    driven
}

/// Says bye on a signal, closes the session and returns `e`.
fn leave(mut link: ZenohVehicleLink, e: Error) -> Result<u64> {
    if matches!(e, Error::Stopped(_)) {
        link.bye(0)?;
    }
    link.close()?;
    Err(e)
}
