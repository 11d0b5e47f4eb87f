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

/// The vehicle's Zenoh side: its session to the world and the other
/// vehicles, the frames it received, its presence.
pub struct ZenohVehicleLink {
    session: Session,
    vehicle: usize,
    fleet: u64,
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
    opts: VehicleOptions,
    out: Arc<ControlOut>,
    /// The world's messages in.
    opener: Opener,
    /// The other vehicles' pings in (opened on Zenoh's callback thread).
    ping_opener: Arc<Mutex<Opener>>,
    /// Whether a message on the sense key that does not verify was reported.
    warned: bool,
    /// Payload bytes published (frames, reports, pings).
    pub bytes_out: u64,
}

/// Opens a ping: the sender's incarnation id, if the envelope verifies.
fn open_ping(opener: &Mutex<Opener>, from: usize, bytes: &[u8]) -> Option<u32> {
    let mut o = opener.lock().ok()?;
    let body = o.open(Stream::Peer, Member::Vehicle(from), bytes)?;
    Some(u32::from_le_bytes(<[u8; 4]>::try_from(body).ok()?))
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
        for (f, c) in configs.iter().enumerate() {
            let (ftx, frames_rx) = mpsc::channel();
            subs.push(transport::subscribe(
                &session,
                &keys::observer_frames(fleet, f),
                ftx,
            )?);
            inboxes.push(FrameInbox::new(
                c.clone(),
                &opts.credentials,
                vehicle,
                frames_rx,
            ));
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
        let pinger = {
            let stop = Arc::clone(&stop);
            let out = Arc::clone(&out);
            let key = keys::peer(fleet, vehicle);
            std::thread::spawn(move || {
                while !stop.load(Ordering::Relaxed) {
                    let ping = incarnation.to_le_bytes();
                    if out.send(&key, Stream::Peer, None, &ping).is_err() {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(100));
                }
            })
        };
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
            bytes_out: 0,
        })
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

    /// Stops pinging and closes the session.
    ///
    /// # Errors
    /// [`Error::Zenoh`].
    pub fn close(mut self) -> Result<()> {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(p) = self.pinger.take() {
            // A panicked pinger only means no more pings.
            let _ = p.join();
        }
        self.session.close().wait().map_err(Error::zenoh)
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
        loop {
            if !self.greeted {
                let hello = ToWorld::Hello {
                    vehicle: self.vehicle,
                    fingerprints: self.fingerprints.clone(),
                    incarnation: self.incarnation,
                    heard: self.heard_now(),
                };
                self.send(&hello)?;
            }
            let wait = if self.greeted {
                self.opts.idle_timeout
            } else {
                Duration::from_millis(200)
            };
            match self.rx.recv_timeout(wait) {
                Ok(sample) => {
                    let Some(body) = self
                        .opener
                        .open(Stream::Sense, Member::World, &sample.bytes)
                    else {
                        if !self.warned {
                            self.warned = true;
                            eprintln!(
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
                        Err(e) => eprintln!("vehicle {}: ignored: {e}", self.vehicle),
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if started.elapsed() >= self.opts.idle_timeout {
                        return Err(Error::Timeout(format!(
                            "vehicle {}: nothing from the world for {:?}",
                            self.vehicle, self.opts.idle_timeout
                        )));
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Zenoh("subscriber closed".into()));
                }
            }
        }
    }

    /// For a restarted vehicle: waits for the world's join prior (`None` if
    /// the run ended first).
    ///
    /// # Errors
    /// A transport failure, a timeout, a refusal, or a slot before the prior.
    pub fn wait_join(&mut self) -> Result<Option<JoinPrior>> {
        match self.next_message()? {
            ToVehicle::Join(p) => Ok(Some(p)),
            ToVehicle::End => Ok(None),
            ToVehicle::Slot(t) => Err(Error::Protocol(format!(
                "vehicle {}: slot {} before the join prior",
                self.vehicle, t.k
            ))),
            ToVehicle::Refused { .. } => Err(Error::Protocol("refused".into())),
        }
    }
}

/// `[0x…, 0x…]`.
fn hex_list(v: &[u64]) -> String {
    let items: Vec<String> = v.iter().map(|f| format!("{f:#018x}")).collect();
    format!("[{}]", items.join(", "))
}

impl SlotSource for ZenohVehicleLink {
    fn next_slot(&mut self) -> Result<Option<Vec<SlotTick>>> {
        loop {
            match self.next_message()? {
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
                ToVehicle::Join(_) => {
                    eprintln!("vehicle {}: ignored a join prior mid-run", self.vehicle);
                }
                ToVehicle::Refused { .. } => {}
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
}
