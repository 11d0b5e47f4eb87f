//! The vehicle's Zenoh side: its session to the world and the other
//! vehicles, the frames it received, its presence; every control message
//! in and out sealed ([`crate::control`]).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use coopnav::{FleetConfig, JoinPrior};
use zenoh::{Session, Wait};

use super::inbox::FrameInbox;
use super::{SlotSink, SlotSource, VehicleOptions, fingerprints, incarnation};
use crate::control::{self, ControlOut, Opener, Sealer, Stream};
use crate::error::{Error, Result};
use crate::pki::Member;
use crate::transport::{self, Received};
use crate::wire::{SlotTick, ToVehicle, ToWorld, VehicleReport};
use crate::{acl, keys, procstat};

/// How long a vehicle waits for its session to close when it leaves.
pub(crate) const CLOSE_TIMEOUT: Duration = Duration::from_secs(1);

/// The vehicle's Zenoh side: its session to the world and the other
/// vehicles, the frames it received, its presence.
pub struct ZenohVehicleLink {
    pub(super) session: Session,
    pub(super) vehicle: usize,
    pub(super) fleet: u64,
    fingerprints: Vec<u64>,
    rx: mpsc::Receiver<Received>,
    /// Per observer fleet (`[0]` the driving one), its frames.
    inboxes: Vec<FrameInbox>,
    _subs: Vec<zenoh::pubsub::Subscriber<()>>,
    heard: Arc<Mutex<BTreeMap<usize, u32>>>,
    stop: Arc<AtomicBool>,
    pinger: Option<std::thread::JoinHandle<()>>,
    greeted: bool,
    incarnation: u32,
    pub(super) opts: VehicleOptions,
    pub(super) out: Arc<ControlOut>,
    /// The world's messages in.
    opener: Opener,
    /// The other vehicles' pings in (opened on Zenoh's callback thread).
    ping_opener: Arc<Mutex<Opener>>,
    /// Whether a message on the sense key that does not verify was reported.
    warned: bool,
    /// The first slot, received while waiting to start.
    pending: Option<crate::wire::SlotMsg>,
    /// Whether writing the state file failed (reported once).
    state_failed: bool,
    /// Payload bytes published (frames, reports, pings).
    pub bytes_out: u64,
    /// A clocked vehicle's frames of the driving fleet (its inbox gets
    /// none: the clock's loop takes them, [`super::clocked::SlotFrames`]).
    pub(super) clocked_frames: Option<mpsc::Receiver<Received>>,
}

/// Opens a ping: the sender's incarnation id, if the envelope verifies.
fn open_ping(opener: &Mutex<Opener>, from: usize, bytes: &[u8]) -> Option<u32> {
    let mut o = opener.lock().ok()?;
    let body = o.open(Stream::Peer, Member::Vehicle(from), bytes)?;
    Some(u32::from_le_bytes(<[u8; 4]>::try_from(body).ok()?))
}

/// A clocked vehicle's driving-fleet frames go to the clock's loop
/// (`clocked`), its inbox gets an idle channel and is never asked.
fn take_clocked(
    clocked: bool,
    rx: mpsc::Receiver<Received>,
    kept: &mut Option<mpsc::Receiver<Received>>,
) -> mpsc::Receiver<Received> {
    if !clocked {
        return rx;
    }
    *kept = Some(rx);
    mpsc::channel().1
}

/// Pings `key` with `incarnation` every 100 ms until `stop`.
fn spawn_pinger(
    stop: Arc<AtomicBool>,
    out: Arc<ControlOut>,
    key: String,
    incarnation: u32,
) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        while !stop.load(Ordering::Relaxed) {
            let ping = incarnation.to_le_bytes();
            if out.send(&key, Stream::Peer, None, &ping).is_err() {
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    })
}

impl ZenohVehicleLink {
    /// Opens a peer session (listening on `opts.listen`, connected to
    /// `opts.connect`, mutual TLS with `opts.tls` and the fleet's access
    /// control), subscribes to its sense key, the frames of every observer
    /// fleet of `configs` (`[0]` the driving one) and the presence pings,
    /// and starts pinging.
    ///
    /// # Errors
    /// [`Error::Zenoh`] or [`Error::Args`] from [`transport::open`]; no
    /// configuration at all.
    pub fn connect(
        vehicle: usize,
        configs: &[FleetConfig],
        opts: VehicleOptions,
    ) -> Result<ZenohVehicleLink> {
        let config = configs
            .first()
            .ok_or_else(|| Error::Args("a vehicle needs an observer".into()))?;
        let fleet = config.fleet_id;
        let acl = acl::fleet_acl(fleet, config.n_vehicles);
        let session = transport::open(&opts.listen, &opts.connect, &opts.tls, Some(&acl))?;
        let me = Member::Vehicle(vehicle);
        let auth = control::control_auth(&opts.credentials, fleet);
        let out = Arc::new(ControlOut::new(
            session.clone(),
            Sealer::new(auth.clone(), me),
        ));
        let ping_opener = Arc::new(Mutex::new(Opener::new(auth.clone(), me)));
        let (tx, rx) = mpsc::channel();
        let mut subs = vec![transport::subscribe(
            &session,
            &keys::sense(fleet, vehicle),
            tx,
        )?];
        // Frames before pings: a peer that hears our pings knows our frame
        // subscriptions too.
        let mut inboxes = Vec::with_capacity(configs.len());
        let mut clocked = None;
        for (f, c) in configs.iter().enumerate() {
            let (ftx, frames_rx) = mpsc::channel();
            subs.push(transport::subscribe(
                &session,
                &keys::observer_frames(fleet, f),
                ftx,
            )?);
            let rx = take_clocked(f == 0 && opts.clock.is_some(), frames_rx, &mut clocked);
            inboxes.push(FrameInbox::new(c.clone(), &opts.credentials, vehicle, rx));
        }
        let heard: Arc<Mutex<BTreeMap<usize, u32>>> = Arc::default();
        let incarnation = incarnation();
        {
            let heard = Arc::clone(&heard);
            let out = Arc::clone(&out);
            let opener = Arc::clone(&ping_opener);
            let report_key = keys::input(fleet, vehicle);
            let sub = session
                .declare_subscriber(keys::peers(fleet))
                .callback(move |sample| {
                    let Some(j) = keys::vehicle_of(sample.key_expr().as_str()) else {
                        return;
                    };
                    if j == vehicle {
                        return;
                    }
                    let bytes = sample.payload().to_bytes();
                    let Some(peer) = open_ping(&opener, j, &bytes) else {
                        return;
                    };
                    let snapshot = {
                        let Ok(mut h) = heard.lock() else { return };
                        if h.insert(j, peer) == Some(peer) {
                            return;
                        }
                        h.iter().map(|(&v, &p)| (v, p)).collect()
                    };
                    let msg = ToWorld::Heard {
                        vehicle,
                        heard: snapshot,
                    };
                    // Best effort: the next hello or report carries it too.
                    let _ = out.send(
                        &report_key,
                        Stream::Input,
                        Some(Member::World),
                        &msg.encode(),
                    );
                })
                .wait()
                .map_err(Error::zenoh)?;
            subs.push(sub);
        }
        let stop = Arc::new(AtomicBool::new(false));
        let pinger = spawn_pinger(
            Arc::clone(&stop),
            Arc::clone(&out),
            keys::peer(fleet, vehicle),
            incarnation,
        );
        Ok(ZenohVehicleLink {
            session,
            vehicle,
            fleet,
            fingerprints: fingerprints(configs),
            rx,
            inboxes,
            _subs: subs,
            heard,
            stop,
            pinger: Some(pinger),
            greeted: false,
            incarnation,
            opts,
            out,
            opener: Opener::new(auth, me),
            ping_opener,
            warned: false,
            pending: None,
            state_failed: false,
            bytes_out: 0,
            clocked_frames: clocked,
        })
    }

    /// Says hello every 200 ms until UNIX time `t_us` (a clocked vehicle
    /// waiting for the mission start): `false` if the world ended the run
    /// meanwhile.
    ///
    /// # Errors
    /// [`Error::Refused`] if the world refuses or declines the vehicle; a
    /// transport failure; [`Error::Stopped`].
    pub fn greet_until(&mut self, t_us: i64) -> Result<bool> {
        let mut hello_at: Option<Instant> = None;
        while super::clock::unix_now_us() < t_us {
            crate::stop::check()?;
            if hello_at.is_none_or(|t| t.elapsed() >= Duration::from_millis(200)) {
                let hello = ToWorld::Hello {
                    vehicle: self.vehicle,
                    fingerprints: self.fingerprints.clone(),
                    incarnation: self.incarnation,
                    heard: self.heard_now(),
                };
                self.send(&hello)?;
                hello_at = Some(Instant::now());
            }
            let wait = super::clock::instant_of(t_us)
                .saturating_duration_since(Instant::now())
                .min(crate::stop::POLL);
            match self.rx.recv_timeout(wait) {
                Ok(sample) => {
                    if let Some(msg) = self.open_world(&sample) {
                        match msg {
                            ToVehicle::End => return Ok(false),
                            ToVehicle::Refused { fingerprints } => {
                                return Err(self.refused(&fingerprints));
                            }
                            ToVehicle::Declined { reason } => {
                                return Err(Error::Refused(format!(
                                    "the world cannot take vehicle {} into the run: {reason}",
                                    self.vehicle
                                )));
                            }
                            _ => {}
                        }
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Zenoh("subscriber closed".into()));
                }
            }
        }
        self.greeted = true;
        Ok(true)
    }

    /// Whether the world has ended the run (what has arrived, no wait).
    ///
    /// # Errors
    /// [`Error::Stopped`] on a signal.
    pub fn poll_end(&mut self) -> Result<bool> {
        crate::stop::check()?;
        while let Ok(sample) = self.rx.try_recv() {
            if let Some(ToVehicle::End) = self.open_world(&sample) {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Waits for the world's end message, at most `--idle-timeout`.
    ///
    /// # Errors
    /// [`Error::Timeout`] when it does not come; [`Error::Stopped`].
    pub fn wait_end(&mut self) -> Result<()> {
        let started = Instant::now();
        while !self.poll_end()? {
            if started.elapsed() >= self.opts.idle_timeout {
                return Err(Error::Timeout(format!(
                    "--idle-timeout {} s elapsed: vehicle {} ran its last slot and the world sent no end",
                    self.opts.idle_timeout.as_secs_f64(),
                    self.vehicle
                )));
            }
            std::thread::sleep(crate::stop::POLL);
        }
        Ok(())
    }

    /// A message from the world, if it verifies and decodes.
    fn open_world(&mut self, sample: &Received) -> Option<ToVehicle> {
        let body = self
            .opener
            .open(Stream::Sense, Member::World, &sample.bytes)?;
        ToVehicle::decode(body).ok()
    }

    fn refused(&self, theirs: &[u64]) -> Error {
        Error::Refused(format!(
            "the world refuses vehicle {}: its configuration fingerprints {} are not the world's {}",
            self.vehicle,
            hex_list(&self.fingerprints),
            hex_list(theirs)
        ))
    }

    fn heard_now(&self) -> Vec<(usize, u32)> {
        self.heard
            .lock()
            .map(|h| h.iter().map(|(&v, &p)| (v, p)).collect())
            .unwrap_or_default()
    }

    fn send(&mut self, msg: &ToWorld) -> Result<()> {
        let key = keys::input(self.fleet, self.vehicle);
        let n = self
            .out
            .send(&key, Stream::Input, Some(Member::World), &msg.encode())?;
        self.bytes_out += n as u64;
        Ok(())
    }

    /// Control messages dropped so far (from the world and from the
    /// other vehicles' pings).
    pub fn control_rejected(&self) -> u64 {
        let pings = self.ping_opener.lock().map_or(0, |o| o.rejected.total());
        self.opener.rejected.total() + pings
    }

    /// Tells the world what this process used, after the last slot.
    ///
    /// # Errors
    /// A transport failure.
    pub fn bye(&mut self, slots: u64) -> Result<()> {
        let control_rejected = self.control_rejected();
        self.send(&ToWorld::Bye {
            vehicle: self.vehicle,
            slots,
            cpu_ms: procstat::cpu_ms(),
            max_rss_kib: procstat::max_rss_kib(),
            control_rejected,
        })
    }

    /// Stops pinging and closes the session, waiting at most
    /// [`CLOSE_TIMEOUT`]: when a peer (the world, a vehicle) has left just
    /// before, zenoh 1.10.2's close waits for the reconnection attempt to
    /// it to time out (10 s; seen on 127.0.0.1 in about one run of two).
    ///
    /// # Errors
    /// [`Error::Zenoh`] for a close that fails (not one that times out:
    /// the process is leaving anyway).
    pub fn close(mut self) -> Result<()> {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(p) = self.pinger.take() {
            // A panicked pinger only means no more pings.
            let _ = p.join();
        }
        // Closed on a thread of its own, so that a close stuck behind a
        // reconnection attempt holds up nothing.
        let session = self.session.clone();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            // The receiver may have given up: then nobody needs the result.
            let _ = tx.send(session.close().wait());
        });
        match rx.recv_timeout(CLOSE_TIMEOUT) {
            Ok(closed) => closed.map_err(Error::zenoh),
            // A peer left first: the process leaves anyway, its links
            // close with it.
            Err(_) => Ok(()),
        }
    }

    /// The next message from the world that verifies. Until the first one,
    /// says hello every 200 ms: the world's subscription may not have
    /// reached us yet.
    ///
    /// # Errors
    /// [`Error::Refused`] if the world refuses this vehicle's
    /// configuration; a timeout; a transport failure.
    fn next_message(&mut self) -> Result<ToVehicle> {
        let started = Instant::now();
        let mut hello_at: Option<Instant> = None;
        loop {
            crate::stop::check()?;
            let hello_due = hello_at.is_none_or(|t| t.elapsed() >= Duration::from_millis(200));
            if !self.greeted && hello_due {
                let hello = ToWorld::Hello {
                    vehicle: self.vehicle,
                    fingerprints: self.fingerprints.clone(),
                    incarnation: self.incarnation,
                    heard: self.heard_now(),
                };
                self.send(&hello)?;
                hello_at = Some(Instant::now());
            }
            // In steps, so that a signal is seen within one.
            match self.rx.recv_timeout(crate::stop::POLL) {
                Ok(sample) => {
                    let Some(body) = self
                        .opener
                        .open(Stream::Sense, Member::World, &sample.bytes)
                    else {
                        if !self.warned {
                            self.warned = true;
                            crate::err!(
                                "vehicle {}: dropped a message on its sense key that does not verify \
                                 (forged, replayed, or another fleet key or mission than the world's)",
                                self.vehicle
                            );
                        }
                        continue;
                    };
                    match ToVehicle::decode(body) {
                        Ok(ToVehicle::Refused { fingerprints }) => {
                            return Err(Error::Refused(format!(
                                "the world refuses vehicle {}: its configuration fingerprints {} are not the world's {}",
                                self.vehicle,
                                hex_list(&self.fingerprints),
                                hex_list(&fingerprints)
                            )));
                        }
                        Ok(msg) => {
                            self.greeted = true;
                            return Ok(msg);
                        }
                        Err(e) => crate::err!("vehicle {}: ignored: {e}", self.vehicle),
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if started.elapsed() >= self.opts.idle_timeout {
                        return Err(Error::Timeout(format!(
                            "--idle-timeout {} s elapsed: vehicle {} heard nothing from the world{}",
                            self.opts.idle_timeout.as_secs_f64(),
                            self.vehicle,
                            if self.greeted {
                                ""
                            } else {
                                " (is it up, with the same --fleet-id, authority, fleet key and --mission?)"
                            }
                        )));
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Zenoh("subscriber closed".into()));
                }
            }
        }
    }

    /// Waits for the world to take this process in: slot 1 of a fleet
    /// starting ([`Start::Fresh`]), a join prior of a planned restart or of
    /// a process that came back (or started late) by itself, or the end of
    /// the run. A slot of a fleet already running (sent to this vehicle's
    /// predecessor) is skipped, and the hellos go on, until the world takes
    /// this process in.
    ///
    /// # Errors
    /// A transport failure, a timeout, a refusal or a declined join
    /// ([`Error::Refused`]), [`Error::Stopped`].
    pub fn wait_start(&mut self) -> Result<Start> {
        let mut told = false;
        loop {
            match self.next_message()? {
                ToVehicle::Slot(t) if t.k == 1 => {
                    self.pending = Some(t);
                    return Ok(Start::Fresh);
                }
                ToVehicle::Slot(t) => {
                    if !told {
                        told = true;
                        crate::err!(
                            "vehicle {}: slot {} of a fleet already running: waiting for the world to take this process in",
                            self.vehicle,
                            t.k
                        );
                    }
                    self.greeted = false;
                }
                ToVehicle::Join(p) => return Ok(Start::Join(p)),
                ToVehicle::Rejoin(p) => return Ok(Start::Rejoin(p)),
                ToVehicle::End => return Ok(Start::End),
                ToVehicle::Declined { reason } => {
                    return Err(Error::Refused(format!(
                        "the world cannot take vehicle {} into the run: {reason}",
                        self.vehicle
                    )));
                }
                ToVehicle::Refused { .. } => self.greeted = false,
            }
        }
    }
}

/// How a vehicle process enters the run ([`ZenohVehicleLink::wait_start`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// With the fleet, at slot 1.
    Fresh,
    /// Into the running fleet, with the prior of a planned restart (used as
    /// it is, as the in-process harness does).
    Join(JoinPrior),
    /// Into the running fleet, with the prior the world drew for a process
    /// that came back without a plan (the state file may tighten it).
    Rejoin(JoinPrior),
    /// The run ended first.
    End,
}

/// `[0x…, 0x…]`.
fn hex_list(v: &[u64]) -> String {
    let items: Vec<String> = v.iter().map(|f| format!("{f:#018x}")).collect();
    format!("[{}]", items.join(", "))
}

impl SlotSource for ZenohVehicleLink {
    fn next_slot(&mut self) -> Result<Option<Vec<SlotTick>>> {
        loop {
            let next = match self.pending.take() {
                Some(first) => ToVehicle::Slot(first),
                None => self.next_message()?,
            };
            match next {
                ToVehicle::Slot(msg) => {
                    let k = msg.k;
                    let timeout = self.opts.frame_timeout;
                    let mut ticks = Vec::with_capacity(self.inboxes.len());
                    for (f, inbox) in self.inboxes.iter_mut().enumerate() {
                        let verdict = match f {
                            0 => msg.frame,
                            f => msg.shadows.get(f - 1).copied().flatten(),
                        };
                        let received = inbox.frames_for(k, verdict, timeout)?;
                        // As in `coopnav_sim`: the driving fleet knows the
                        // others' inputs only at launch, a shadow fleet is
                        // told the driving fleet's applied inputs.
                        let applied_inputs = match f {
                            0 if k == 1 => self.opts.launch.clone(),
                            0 => None,
                            _ => (!msg.applied.is_empty()).then(|| msg.applied.clone()),
                        };
                        ticks.push(SlotTick {
                            k,
                            measurements: msg.measurements.clone(),
                            received,
                            want_set: msg.want_set,
                            applied_inputs,
                        });
                    }
                    return Ok(Some(ticks));
                }
                ToVehicle::End => return Ok(None),
                ToVehicle::Join(_) | ToVehicle::Rejoin(_) => {
                    crate::err!("vehicle {}: ignored a join prior mid-run", self.vehicle);
                }
                ToVehicle::Refused { .. } | ToVehicle::Declined { .. } => {}
            }
        }
    }
}

impl SlotSink for ZenohVehicleLink {
    fn publish_frame(&mut self, fleet: usize, frame: Vec<u8>) -> Result<()> {
        let inbox = self
            .inboxes
            .get_mut(fleet)
            .ok_or_else(|| Error::Protocol(format!("no observer fleet {fleet}")))?;
        inbox.published(&frame);
        let key = keys::observer_frame(self.fleet, fleet, self.vehicle);
        self.bytes_out += transport::put(&self.session, &key, frame)? as u64;
        Ok(())
    }
    fn answered(&mut self, k: u64, mut frame_crcs: Vec<Option<u32>>) -> Result<()> {
        let frame_crc = if frame_crcs.is_empty() {
            None
        } else {
            frame_crcs.remove(0)
        };
        self.send(&ToWorld::Answered {
            k,
            vehicle: self.vehicle,
            frame_crc,
            shadow_crcs: frame_crcs,
        })
    }
    fn report(&mut self, mut report: VehicleReport) -> Result<()> {
        report.heard = self.heard_now();
        self.send(&ToWorld::Report(Box::new(report)))
    }
    fn settled(&mut self, node: &coopnav::Node, input: [f64; 2]) -> Result<()> {
        let Some(file) = &self.opts.state else {
            return Ok(());
        };
        let state = file.state_of(node, &self.fingerprints, input);
        // A state that cannot be written costs a later restart its
        // tightening, not this run: said once, and the run goes on.
        if let Err(e) = state.save(&file.path)
            && !self.state_failed
        {
            self.state_failed = true;
            crate::err!(
                "vehicle {}: the state file {} cannot be written: {e}",
                self.vehicle,
                file.path.display()
            );
        }
        Ok(())
    }
}
