//! Control messages sealed like frames: every message on the sense, input
//! and presence keys carries a tag under the fleet key and the mission, its
//! sender, its recipient and a sequence number, and is checked before
//! anything of it is used.
//!
//! # Envelope
//! ```text
//! magic 0xC9 | version | stream | from | to | seq (u64 LE) | body … | tag (8 B)
//! ```
//! * `stream`: which kind of key it travels on ([`Stream`]): a slot message
//!   replayed as a report, or a ping as a slot message, never opens.
//! * `from`, `to`: the parties ([`Member`]: the world, or vehicle `i`; `to`
//!   may be [`EVERY_VEHICLE`] for presence pings). A receiver refuses a
//!   message whose sender is not the owner of the key it arrived on, or that
//!   is addressed to someone else, so one vehicle's measurements never reach
//!   another.
//! * `seq`: strictly increasing per sender process, started at the wall
//!   clock in microseconds and advanced by at least one per message
//!   ([`Sealer`]), so that a restarted process continues above its
//!   predecessor. A receiver keeps the last `seq` it accepted per stream and
//!   sender and drops anything not newer ([`Opener`]): a replayed slot tick,
//!   report or end does nothing.
//! * the tag: [`FrameAuth::seal`] with [`Domain::Control`], under the keys
//!   of the fleet's control configuration ([`control_auth`]: the fleet key,
//!   the mission and the fleet id). It covers every byte before it.
//!
//! The control keys do not depend on the rest of the configuration on
//! purpose: the world must be able to *authenticate* the hello of a vehicle
//! configured differently in order to refuse it, and the vehicle the
//! refusal ([`crate::wire::ToVehicle::Refused`]). Agreement on the
//! configuration is checked explicitly, by the 64-bit configuration
//! fingerprint every hello carries; the frames themselves are bound to the
//! whole configuration by their own tags ([`coopnav::auth`]).
//!
//! A message that fails any check is dropped and counted ([`Rejected`]),
//! never acted on.

use std::collections::BTreeMap;
use std::sync::Mutex;

use coopnav::FleetConfig;
use coopnav::auth::{Credentials, Domain, FrameAuth, TAG_BYTES};
use zenoh::Session;

use crate::error::{Error, Result};
use crate::pki::Member;
use crate::transport;

/// First byte of every control envelope.
pub const CONTROL_MAGIC: u8 = 0xC9;
/// The envelope layout this module writes and reads.
pub const CONTROL_VERSION: u8 = 1;
/// Vehicles a fleet over this transport may have (ids `0 … 253`).
pub const MAX_VEHICLES: usize = 254;
/// `to` of a message for every vehicle (presence pings).
pub const EVERY_VEHICLE: u8 = 0xFE;
const WORLD: u8 = 0xFF;
/// Bytes of the envelope before the body.
pub const HEADER_BYTES: usize = 13;
/// Bytes an envelope adds to its body (header and tag).
pub const OVERHEAD_BYTES: usize = HEADER_BYTES + TAG_BYTES;

/// The kind of key a control message travels on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stream {
    /// `coopnav/<fleet>/sense/<vehicle>`: world → vehicle.
    Sense,
    /// `coopnav/<fleet>/input/<vehicle>`: vehicle → world.
    Input,
    /// `coopnav/<fleet>/peer/<vehicle>`: vehicle → every vehicle.
    Peer,
}

impl Stream {
    fn byte(self) -> u8 {
        match self {
            Stream::Sense => 1,
            Stream::Input => 2,
            Stream::Peer => 3,
        }
    }
}

/// The byte of a party. A vehicle id beyond [`MAX_VEHICLES`] (which the run
/// options refuse) maps to [`EVERY_VEHICLE`], which is never accepted as a
/// sender and never names one vehicle.
fn party(m: Member) -> u8 {
    match m {
        Member::World => WORLD,
        Member::Vehicle(i) => u8::try_from(i)
            .ok()
            .filter(|&b| usize::from(b) < MAX_VEHICLES)
            .unwrap_or(EVERY_VEHICLE),
    }
}

fn member(b: u8) -> Option<Member> {
    match b {
        WORLD => Some(Member::World),
        EVERY_VEHICLE => None,
        i => Some(Member::Vehicle(usize::from(i))),
    }
}

/// The keys control messages of fleet `fleet_id` are sealed with: those of
/// the fleet's *control configuration* (the default configuration with the
/// fleet's id), bound to the fleet key, the mission and the fleet id only.
pub fn control_auth(credentials: &Credentials, fleet_id: u64) -> FrameAuth {
    let control = FleetConfig {
        fleet_id,
        ..FleetConfig::default()
    };
    FrameAuth::new(credentials, &control)
}

/// The wall clock in microseconds since 1970 (0 before it).
fn now_micros() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX))
}

/// Seals one process's control messages.
pub struct Sealer {
    auth: FrameAuth,
    from: u8,
    seq: u64,
}

impl Sealer {
    /// The sealer of `me`, with the fleet's control keys `auth`
    /// ([`control_auth`]).
    pub fn new(auth: FrameAuth, me: Member) -> Sealer {
        Sealer {
            auth,
            from: party(me),
            seq: 0,
        }
    }

    /// `body` in an envelope for `to` (`None`: every vehicle) on `stream`,
    /// with the next sequence number, sealed.
    pub fn seal(&mut self, stream: Stream, to: Option<Member>, body: &[u8]) -> Vec<u8> {
        self.seq = self.seq.saturating_add(1).max(now_micros());
        let mut env = Vec::with_capacity(OVERHEAD_BYTES + body.len());
        env.extend_from_slice(&[
            CONTROL_MAGIC,
            CONTROL_VERSION,
            stream.byte(),
            self.from,
            to.map_or(EVERY_VEHICLE, party),
        ]);
        env.extend_from_slice(&self.seq.to_le_bytes());
        env.extend_from_slice(body);
        self.auth.seal(Domain::Control, &env)
    }
}

/// A process's control messages out: seals and publishes each under one
/// lock, so that messages leave in the order of their sequence numbers even
/// when several threads send (the vehicle's pings, its reports).
pub struct ControlOut {
    session: Session,
    sealer: Mutex<Sealer>,
}

impl ControlOut {
    /// Sends on `session` with `sealer`.
    pub fn new(session: Session, sealer: Sealer) -> ControlOut {
        ControlOut {
            session,
            sealer: Mutex::new(sealer),
        }
    }

    /// Seals `body` for `to` on `stream` and publishes it on `key`. Returns
    /// the bytes published (body, envelope and tag).
    ///
    /// # Errors
    /// [`Error::Zenoh`] if Zenoh refuses; [`Error::Protocol`] if another
    /// sending thread panicked.
    pub fn send(
        &self,
        key: &str,
        stream: Stream,
        to: Option<Member>,
        body: &[u8],
    ) -> Result<usize> {
        let mut sealer = self
            .sealer
            .lock()
            .map_err(|_| Error::Protocol("control sealer poisoned".into()))?;
        let sealed = sealer.seal(stream, to, body);
        transport::put(&self.session, key, sealed)
    }
}

/// Why a control message was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Reject {
    /// The tag does not verify (forged, corrupted, unsealed, another key,
    /// mission or fleet), or the message is too short to carry one.
    Tag,
    /// Authentic, but not an envelope of this layout.
    Layout,
    /// Authentic, but sealed for another kind of key.
    Stream,
    /// Authentic, but its sender does not own the key it came on.
    Sender,
    /// Authentic, but addressed to someone else.
    Recipient,
    /// Authentic, but not newer than the last accepted from its sender: a
    /// replay.
    Stale,
}

/// Counts of dropped control messages, by reason.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Rejected(pub BTreeMap<Reject, u64>);

impl Rejected {
    /// All of them.
    pub fn total(&self) -> u64 {
        self.0.values().sum()
    }

    /// Those of one reason.
    pub fn of(&self, r: Reject) -> u64 {
        self.0.get(&r).copied().unwrap_or(0)
    }
}

/// Opens the control messages addressed to one process.
pub struct Opener {
    auth: FrameAuth,
    me: Member,
    last: BTreeMap<(Stream, u8), u64>,
    /// What was dropped so far.
    pub rejected: Rejected,
}

impl Opener {
    /// The opener of `me`, with the fleet's control keys `auth`.
    pub fn new(auth: FrameAuth, me: Member) -> Opener {
        Opener {
            auth,
            me,
            last: BTreeMap::new(),
            rejected: Rejected::default(),
        }
    }

    /// The body of `sealed`, which arrived on a `stream` key owned by
    /// `owner` (the world for sense keys, vehicle `j` for `…/j` input and
    /// presence keys), if it verifies, is of that stream and owner, is for
    /// this process (or for every vehicle, on presence keys) and is newer
    /// than the last one accepted from its sender on that stream. Anything
    /// else is counted in [`Opener::rejected`] and `None`.
    pub fn open<'a>(
        &mut self,
        stream: Stream,
        owner: Member,
        sealed: &'a [u8],
    ) -> Option<&'a [u8]> {
        match self.check(stream, owner, sealed) {
            Ok(body) => Some(body),
            Err(r) => {
                *self.rejected.0.entry(r).or_default() += 1;
                None
            }
        }
    }

    fn check<'a>(
        &mut self,
        stream: Stream,
        owner: Member,
        sealed: &'a [u8],
    ) -> Result<&'a [u8], Reject> {
        let env = self
            .auth
            .open(Domain::Control, sealed)
            .map_err(|_| Reject::Tag)?;
        if env.len() < HEADER_BYTES || env[0] != CONTROL_MAGIC || env[1] != CONTROL_VERSION {
            return Err(Reject::Layout);
        }
        if env[2] != stream.byte() {
            return Err(Reject::Stream);
        }
        let from = env[3];
        if member(from) != Some(owner) {
            return Err(Reject::Sender);
        }
        let to = env[4];
        let for_me = match stream {
            Stream::Peer => to == EVERY_VEHICLE,
            Stream::Sense | Stream::Input => member(to) == Some(self.me),
        };
        if !for_me {
            return Err(Reject::Recipient);
        }
        let mut s = [0u8; 8];
        s.copy_from_slice(&env[5..HEADER_BYTES]);
        let seq = u64::from_le_bytes(s);
        let last = self.last.entry((stream, from)).or_insert(0);
        if seq <= *last {
            return Err(Reject::Stale);
        }
        *last = seq;
        Ok(&env[HEADER_BYTES..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn auth(seed: u64, fleet: u64) -> FrameAuth {
        control_auth(&Credentials::for_simulation(seed), fleet)
    }

    #[test]
    fn only_fresh_authentic_messages_for_this_process_open() {
        let mut world = Sealer::new(auth(1, 0), Member::World);
        let mut v3 = Opener::new(auth(1, 0), Member::Vehicle(3));
        let tick = world.seal(Stream::Sense, Some(Member::Vehicle(3)), b"tick 1");
        let end = world.seal(Stream::Sense, Some(Member::Vehicle(3)), b"end");
        assert_eq!(
            v3.open(Stream::Sense, Member::World, &tick),
            Some(&b"tick 1"[..])
        );
        // A replay of the same message, or of an older one, does nothing.
        assert_eq!(v3.open(Stream::Sense, Member::World, &tick), None);
        assert_eq!(v3.rejected.of(Reject::Stale), 1);
        assert_eq!(
            v3.open(Stream::Sense, Member::World, &end),
            Some(&b"end"[..])
        );
        assert_eq!(v3.open(Stream::Sense, Member::World, &tick), None);
        assert_eq!(v3.rejected.of(Reject::Stale), 2);
        // The unsealed end of the first slice, and every single-byte change.
        let later = world.seal(Stream::Sense, Some(Member::Vehicle(3)), b"end");
        assert_eq!(
            v3.open(Stream::Sense, Member::World, &[0xC7, 0x03, 0x02]),
            None
        );
        for i in 0..later.len() {
            let mut bad = later.clone();
            bad[i] ^= 0x01;
            assert_eq!(
                v3.open(Stream::Sense, Member::World, &bad),
                None,
                "byte {i}"
            );
        }
        assert_eq!(v3.rejected.of(Reject::Tag), 1 + later.len() as u64);
        // The genuine message still opens: nothing above moved the counter.
        assert!(v3.open(Stream::Sense, Member::World, &later).is_some());
        // Another vehicle's message, another stream or sender: refused.
        let for_v1 = world.seal(Stream::Sense, Some(Member::Vehicle(1)), b"y");
        assert_eq!(v3.open(Stream::Sense, Member::World, &for_v1), None);
        assert_eq!(v3.rejected.of(Reject::Recipient), 1);
        let mut v2 = Sealer::new(auth(1, 0), Member::Vehicle(2));
        let ping = v2.seal(Stream::Peer, None, b"p");
        assert_eq!(v3.open(Stream::Sense, Member::World, &ping), None);
        assert_eq!(v3.rejected.of(Reject::Stream), 1);
        assert_eq!(v3.open(Stream::Peer, Member::Vehicle(1), &ping), None);
        assert_eq!(v3.rejected.of(Reject::Sender), 1);
        assert_eq!(
            v3.open(Stream::Peer, Member::Vehicle(2), &ping),
            Some(&b"p"[..])
        );
    }

    #[test]
    fn other_keys_missions_and_fleets_never_open() {
        let body = b"hello";
        let mut opener = Opener::new(auth(1, 0), Member::World);
        for other in [auth(2, 0), auth(1, 5)] {
            let mut s = Sealer::new(other, Member::Vehicle(0));
            let m = s.seal(Stream::Input, Some(Member::World), body);
            assert_eq!(opener.open(Stream::Input, Member::Vehicle(0), &m), None);
        }
        let other_mission = Credentials {
            mission: coopnav::auth::MissionId::for_simulation(9),
            ..Credentials::for_simulation(1)
        };
        let mut s = Sealer::new(control_auth(&other_mission, 0), Member::Vehicle(0));
        let m = s.seal(Stream::Input, Some(Member::World), body);
        assert_eq!(opener.open(Stream::Input, Member::Vehicle(0), &m), None);
        assert_eq!(opener.rejected.of(Reject::Tag), 3);
        assert_eq!(opener.open(Stream::Input, Member::Vehicle(0), &[]), None);
    }

    #[test]
    fn a_restarted_sender_continues_above_its_predecessor() {
        let mut opener = Opener::new(auth(1, 0), Member::World);
        let mut first = Sealer::new(auth(1, 0), Member::Vehicle(2));
        for _ in 0..100 {
            let m = first.seal(Stream::Input, Some(Member::World), b"r");
            assert!(opener.open(Stream::Input, Member::Vehicle(2), &m).is_some());
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
        let mut second = Sealer::new(auth(1, 0), Member::Vehicle(2));
        let m = second.seal(Stream::Input, Some(Member::World), b"hello again");
        assert!(opener.open(Stream::Input, Member::Vehicle(2), &m).is_some());
        assert_eq!(opener.rejected.total(), 0);
    }
}
