//! Authentication of everything a node accepts from outside: the fleet key,
//! the mission identifier and the tags that bind a frame to both.
//!
//! # What it protects
//! An outsider on the channel may overhear, drop, delay, reorder, replay and
//! inject any bytes, but holds no fleet key (`docs/security.md` states the
//! whole threat model). Against it, every frame a node applies must be
//!
//! * **authentic**: sent by a holder of the fleet key, byte for byte;
//! * **of this mission**: a recording of another mission never verifies;
//! * **of this configuration**: a node configured differently (another `n_max`,
//!   another fleet id, …) produces tags that never verify here.
//!
//! # Construction
//! With the 32-byte fleet key `K`, the 16-byte mission identifier `m` and the
//! 64-bit configuration fingerprint `f` ([`config_fingerprint`]), a node
//! derives one key per mission, configuration and purpose with BLAKE3's key
//! derivation mode,
//!
//! ```math
//! K_{m,f,d} = \mathrm{BLAKE3.derive\_key}\big(\texttt{ctx}_d,\; K \,\|\, m \,\|\, f\big),
//! ```
//!
//! where the context string `ctx_d` names the purpose `d` ([`Domain`]:
//! broadcast frames or transport control messages), and tags a message `M` by
//! the first [`TAG_BYTES`] bytes of BLAKE3's keyed hash,
//!
//! ```math
//! \tau(M) = \mathrm{BLAKE3.keyed\_hash}(K_{m,f,d},\, M)_{[0..8)} .
//! ```
//!
//! Mission and fingerprint are *associated data*: they travel in no frame, but
//! a tag computed under any other mission, configuration or purpose is an
//! unrelated 64-bit string. Tags are compared in constant time.
//!
//! # Why 64 bits
//! A receiver accepts at most a few frames per TDMA slot and each forgery
//! attempt must be aimed at one slot (the slot number is covered by the tag),
//! so an attacker who sends `q` frames per slot over a mission of `S` slots
//! succeeds with probability at most `q·S·2⁻⁶⁴`: about `3·10⁻⁹` for 1 000
//! frames per 0.5 s slot over a year. Every byte is airtime on an acoustic
//! link (`docs/frame.md`), and 64 bits is the usual floor when verification
//! attempts are limited; 128-bit tags would cost 8 more bytes per frame.
//!
//! # One fleet key, not one key per vehicle
//! With symmetric tags every verifier holds the key it verifies with, so
//! per-vehicle keys would stop no insider: a node that can verify vehicle
//! `j`'s frames can also forge them. They would only help with asymmetric
//! signatures (64 bytes for Ed25519, as large as the whole paper-mode polygon
//! of a compact frame). The fleet key is therefore one secret per fleet,
//! and the mission identifier makes each mission's keys fresh.
//!
//! This module reads no file, variable or random source (the crate is
//! sans-IO): the transport reads the key and draws the mission identifier.

use ccg_core::measure::RangeBearingNoise;
use subtle::ConstantTimeEq;
use thiserror::Error;

use crate::config::{
    Bounds, FleetConfig, PolygonBudget, Recovery, Reduction, ReferenceVelocity, SyncMode, Variant,
};

/// Bytes of a tag (64 bits; see the [module documentation](self)).
pub const TAG_BYTES: usize = 8;

/// Version of the tag construction, part of every derived key.
const AUTH_VERSION: u64 = 2;

/// Why a key, a mission identifier or a sealed message was refused.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum AuthError {
    /// A key or identifier given as text is not the expected number of hex digits.
    #[error("{what} must be {digits} hexadecimal digits, got {got} characters")]
    Hex {
        /// What was being parsed.
        what: &'static str,
        /// How many digits it needs.
        digits: usize,
        /// How many characters (after trimming whitespace) it had.
        got: usize,
    },
    /// A sealed message shorter than its tag.
    #[error("sealed message of {0} bytes is shorter than its {TAG_BYTES}-byte tag")]
    Truncated(usize),
    /// The tag does not verify: forged, corrupted, of another mission,
    /// configuration or fleet key.
    #[error("tag does not verify under this fleet's key, mission and configuration")]
    BadTag,
}

/// The fleet's secret: 32 bytes shared by every vehicle of the fleet.
///
/// It is never printed: [`Debug`] shows `FleetKey(<redacted>)` and there is
/// no `Display`. [`FleetKey::to_hex`] exists to write a key file.
#[derive(Clone)]
pub struct FleetKey([u8; 32]);

impl std::fmt::Debug for FleetKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FleetKey(<redacted>)")
    }
}

impl PartialEq for FleetKey {
    /// In constant time.
    fn eq(&self, other: &FleetKey) -> bool {
        self.0.ct_eq(&other.0).into()
    }
}

impl Eq for FleetKey {}

impl Drop for FleetKey {
    fn drop(&mut self) {
        // Best effort: the compiler may have copied the bytes elsewhere.
        self.0 = [0; 32];
    }
}

impl FleetKey {
    /// Bytes of a key.
    pub const BYTES: usize = 32;

    /// A key from its 32 bytes (drawn from the operating system's random
    /// source by whoever provisions the fleet).
    pub fn from_bytes(bytes: [u8; 32]) -> FleetKey {
        FleetKey(bytes)
    }

    /// A key from 64 hexadecimal digits; surrounding whitespace (a key file's
    /// trailing newline) is ignored.
    ///
    /// # Errors
    /// [`AuthError::Hex`] unless the text is exactly 64 hex digits.
    pub fn from_hex(text: &str) -> Result<FleetKey, AuthError> {
        parse_hex::<32>("a fleet key", text).map(FleetKey)
    }

    /// The key as 64 lowercase hex digits, to write a key file. Never log it.
    pub fn to_hex(&self) -> String {
        to_hex(&self.0)
    }

    /// A key derived from a simulation seed. **Not a secret**: anyone who
    /// knows the seed knows the key. For simulations and tests only, so that
    /// a seeded run is reproducible bit for bit.
    pub fn for_simulation(seed: u64) -> FleetKey {
        let mut h = blake3::Hasher::new_derive_key("ccg-coopnav simulation fleet key");
        h.update(&seed.to_le_bytes());
        FleetKey(*h.finalize().as_bytes())
    }
}

/// Identifies one mission of a fleet: 16 bytes drawn at random when the
/// mission starts and known to every node that joins it. Not secret.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MissionId(pub [u8; 16]);

impl MissionId {
    /// Bytes of an identifier.
    pub const BYTES: usize = 16;

    /// An identifier from its 16 bytes.
    pub fn from_bytes(bytes: [u8; 16]) -> MissionId {
        MissionId(bytes)
    }

    /// An identifier from 32 hexadecimal digits (surrounding whitespace ignored).
    ///
    /// # Errors
    /// [`AuthError::Hex`] unless the text is exactly 32 hex digits.
    pub fn from_hex(text: &str) -> Result<MissionId, AuthError> {
        parse_hex::<16>("a mission id", text).map(MissionId)
    }

    /// The identifier as 32 lowercase hex digits.
    pub fn to_hex(&self) -> String {
        to_hex(&self.0)
    }

    /// An identifier derived from a simulation seed, so that a seeded run is
    /// reproducible; two seeds give two missions.
    pub fn for_simulation(seed: u64) -> MissionId {
        let mut h = blake3::Hasher::new_derive_key("ccg-coopnav simulation mission id");
        h.update(&seed.to_le_bytes());
        let mut id = [0; 16];
        id.copy_from_slice(&h.finalize().as_bytes()[..16]);
        MissionId(id)
    }
}

/// What a node needs to sign and verify: the fleet key and the mission.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Credentials {
    /// The fleet's secret.
    pub key: FleetKey,
    /// The mission the node takes part in.
    pub mission: MissionId,
}

impl Credentials {
    /// The key and mission of a simulation with `seed` (see
    /// [`FleetKey::for_simulation`]: not secret).
    pub fn for_simulation(seed: u64) -> Credentials {
        Credentials {
            key: FleetKey::for_simulation(seed),
            mission: MissionId::for_simulation(seed),
        }
    }
}

/// What a tag authenticates; each purpose has its own derived key, so a tag
/// of one never verifies as the other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Domain {
    /// A node's TDMA broadcast frame ([`crate::frame`]).
    Frame,
    /// A transport's control messages (presence, slot ticks, reports, end).
    Control,
}

impl Domain {
    fn context(self) -> &'static str {
        match self {
            Domain::Frame => "ccg-coopnav 2026-12 frame tag",
            Domain::Control => "ccg-coopnav 2026-12 control tag",
        }
    }
}

/// The derived keys of one mission and one configuration
/// (`K_{m,f,d}` of the [module documentation](self)).
#[derive(Clone)]
pub struct FrameAuth {
    frame_key: [u8; 32],
    control_key: [u8; 32],
    fingerprint: u64,
}

impl std::fmt::Debug for FrameAuth {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameAuth")
            .field(
                "config_fingerprint",
                &format_args!("{:#018x}", self.fingerprint),
            )
            .finish_non_exhaustive()
    }
}

impl Drop for FrameAuth {
    fn drop(&mut self) {
        self.frame_key = [0; 32];
        self.control_key = [0; 32];
    }
}

impl FrameAuth {
    /// Derives the keys of `credentials`' mission for nodes of `config`.
    pub fn new(credentials: &Credentials, config: &FleetConfig) -> FrameAuth {
        let fingerprint = config_fingerprint(config);
        let derive = |d: Domain| {
            let mut h = blake3::Hasher::new_derive_key(d.context());
            h.update(&AUTH_VERSION.to_le_bytes());
            h.update(&credentials.key.0);
            h.update(&credentials.mission.0);
            h.update(&fingerprint.to_le_bytes());
            *h.finalize().as_bytes()
        };
        FrameAuth {
            frame_key: derive(Domain::Frame),
            control_key: derive(Domain::Control),
            fingerprint,
        }
    }

    /// The configuration fingerprint these keys are bound to.
    pub fn config_fingerprint(&self) -> u64 {
        self.fingerprint
    }

    fn key(&self, domain: Domain) -> &[u8; 32] {
        match domain {
            Domain::Frame => &self.frame_key,
            Domain::Control => &self.control_key,
        }
    }

    /// The tag `τ(bytes)` of `domain`.
    pub fn tag(&self, domain: Domain, bytes: &[u8]) -> [u8; TAG_BYTES] {
        let full = blake3::keyed_hash(self.key(domain), bytes);
        let mut tag = [0; TAG_BYTES];
        tag.copy_from_slice(&full.as_bytes()[..TAG_BYTES]);
        tag
    }

    /// Whether `tag` is `τ(bytes)`, compared in constant time.
    pub fn verify(&self, domain: Domain, bytes: &[u8], tag: &[u8]) -> bool {
        tag.len() == TAG_BYTES && bool::from(self.tag(domain, bytes).ct_eq(tag))
    }

    /// `payload ‖ τ(payload)`.
    pub fn seal(&self, domain: Domain, payload: &[u8]) -> Vec<u8> {
        let mut out = Vec::with_capacity(payload.len() + TAG_BYTES);
        out.extend_from_slice(payload);
        out.extend_from_slice(&self.tag(domain, payload));
        out
    }

    /// The payload of a message [`seal`](Self::seal)ed with these keys.
    ///
    /// # Errors
    /// [`AuthError::Truncated`] for fewer than [`TAG_BYTES`] bytes,
    /// [`AuthError::BadTag`] when the tag does not verify.
    pub fn open<'a>(&self, domain: Domain, sealed: &'a [u8]) -> Result<&'a [u8], AuthError> {
        if sealed.len() < TAG_BYTES {
            return Err(AuthError::Truncated(sealed.len()));
        }
        let (payload, tag) = sealed.split_at(sealed.len() - TAG_BYTES);
        if self.verify(domain, payload, tag) {
            Ok(payload)
        } else {
            Err(AuthError::BadTag)
        }
    }
}

/// The 64-bit configuration fingerprint: BLAKE3 of the tag version, the
/// fleet id and every field of the configuration as 64-bit words in a fixed
/// order (the configuration and its parts destructured without `..`, so a
/// new field must be placed or said to stay out; only the reduction's
/// worker threads, which change no result, stay out), truncated to 64 bits. Two
/// configurations that differ anywhere have unrelated fingerprints (a
/// collision among `n` configurations has probability about `n²·2⁻⁶⁵`).
pub fn config_fingerprint(config: &FleetConfig) -> u64 {
    let mut h = blake3::Hasher::new_derive_key("ccg-coopnav 2026-12 configuration fingerprint");
    h.update(&AUTH_VERSION.to_le_bytes());
    h.update(&config.fleet_id.to_le_bytes());
    for w in canonical_words(config) {
        h.update(&w.to_le_bytes());
    }
    let mut f = [0; 8];
    f.copy_from_slice(&h.finalize().as_bytes()[..8]);
    u64::from_le_bytes(f)
}

/// Every field as 64-bit words, in a fixed order: what the frame
/// fingerprint digests (with `fleet_id` apart, and without the
/// reduction's worker threads, which change no result).
///
/// The configuration and its parts are destructured without `..`, so
/// a new field does not compile until it is placed here (or said to stay
/// out).
fn canonical_words(config: &FleetConfig) -> Vec<u64> {
    let FleetConfig {
        n_vehicles,
        dt,
        n_max,
        n_transmit,
        gain,
        centroid_gain,
        offsets,
        max_speed,
        max_speed_change,
        reference,
        bounds,
        variant,
        precision,
        initial_guess,
        initial_radius,
        sync,
        fleet_id: _,
        recovery,
        reduction,
        polygon,
    } = config;
    let bits = |v: &f64| v.to_bits();
    let mut w: Vec<u64> = vec![
        *n_vehicles as u64,
        dt.to_bits(),
        *n_max as u64,
        *n_transmit as u64,
    ];
    w.extend([gain, centroid_gain, max_speed, max_speed_change].map(bits));
    w.extend(offsets.iter().flatten().map(bits));
    match *reference {
        ReferenceVelocity::Zero => w.push(0),
        ReferenceVelocity::Constant { velocity } => {
            w.push(1);
            w.extend(velocity.iter().map(bits));
        }
        ReferenceVelocity::Turning {
            speed,
            course,
            turn_rate,
        } => {
            w.push(2);
            w.extend([speed, course, turn_rate].iter().map(bits));
        }
    }
    let Bounds {
        disturbance,
        range_bearing: RangeBearingNoise { range, bearing },
        gps_radius,
        relative_radius,
    } = bounds;
    w.extend(
        [
            disturbance,
            &range.0,
            &range.1,
            &bearing.0,
            &bearing.1,
            gps_radius,
            relative_radius,
        ]
        .map(bits),
    );
    w.push(match variant {
        Variant::Ccg => 0,
        Variant::ConstrainedZonotope => 1,
        Variant::NonCooperative => 2,
    });
    w.push(precision.bytes() as u64);
    w.extend(initial_guess.iter().flatten().map(bits));
    w.extend(initial_radius.iter().map(bits));
    match recovery {
        None => w.push(0),
        Some(Recovery {
            after_faults,
            area,
            whole_fleet,
        }) => {
            w.push(1);
            w.push(*after_faults as u64);
            w.push(u64::from(*whole_fleet));
            w.extend([&area.0[0], &area.0[1], &area.1].map(bits));
        }
    }
    let Reduction {
        working_order,
        template_fraction,
        threads: _,
        window: _,
    } = reduction;
    w.push(working_order.map_or(0, |o| o as u64));
    w.push(template_fraction.to_bits());
    // The window in effect (`FleetConfig::coupling_window`: none when it
    // covers the fleet), appended only when there is one: configurations
    // whose sets the window does not change keep the fingerprints they had
    // before it existed.
    if let Some(k) = config.coupling_window() {
        w.push(u64::MAX);
        w.push(k as u64);
    }
    let PolygonBudget {
        initial_directions,
        max_directions,
        refine_tolerance,
    } = polygon;
    w.push(*initial_directions as u64);
    w.push(*max_directions as u64);
    w.push(refine_tolerance.to_bits());
    match *sync {
        SyncMode::Lossless => w.push(0),
        SyncMode::LossTolerant { input_history } => {
            w.push(1);
            w.push(input_history as u64);
        }
    }
    w
}

fn to_hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn parse_hex<const N: usize>(what: &'static str, text: &str) -> Result<[u8; N], AuthError> {
    let t = text.trim();
    let err = || AuthError::Hex {
        what,
        digits: 2 * N,
        got: t.chars().count(),
    };
    if t.len() != 2 * N || !t.is_ascii() {
        return Err(err());
    }
    let mut out = [0; N];
    for (i, byte) in out.iter_mut().enumerate() {
        *byte = u8::from_str_radix(&t[2 * i..2 * i + 2], 16).map_err(|_| err())?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Variant;

    #[test]
    fn hex_round_trips_and_rejects_bad_text() {
        let k = FleetKey::for_simulation(3);
        assert_eq!(
            FleetKey::from_hex(&format!("{}\n", k.to_hex())).unwrap().0,
            k.0
        );
        assert!(FleetKey::from_hex("abc").is_err());
        assert!(FleetKey::from_hex(&"zz".repeat(32)).is_err());
        assert!(FleetKey::from_hex(&"é".repeat(32)).is_err());
        let m = MissionId::for_simulation(3);
        assert_eq!(MissionId::from_hex(&m.to_hex()).unwrap(), m);
        assert_ne!(MissionId::for_simulation(4), m);
    }

    #[test]
    fn the_key_is_never_printed() {
        let c = Credentials::for_simulation(1);
        let hex = c.key.to_hex();
        let shown = format!("{c:?} {:?}", FrameAuth::new(&c, &FleetConfig::default()));
        assert!(!shown.contains(&hex), "{shown}");
        assert!(!shown.contains(&hex[..16]), "{shown}");
    }

    #[test]
    fn tags_depend_on_key_mission_configuration_and_domain() {
        let config = FleetConfig::default();
        let c = Credentials::for_simulation(1);
        let a = FrameAuth::new(&c, &config);
        let msg = b"a frame";
        let sealed = a.seal(Domain::Frame, msg);
        assert_eq!(a.open(Domain::Frame, &sealed).unwrap(), msg);
        assert_eq!(a.open(Domain::Control, &sealed), Err(AuthError::BadTag));
        let other_mission = Credentials {
            key: c.key.clone(),
            mission: MissionId::for_simulation(2),
        };
        let other_key = Credentials {
            key: FleetKey::for_simulation(2),
            mission: c.mission,
        };
        let mut other_config = config.clone();
        other_config.n_max += 1;
        let mut other_fleet = config.clone();
        other_fleet.fleet_id = 1;
        for b in [
            FrameAuth::new(&other_mission, &config),
            FrameAuth::new(&other_key, &config),
            FrameAuth::new(&c, &other_config),
            FrameAuth::new(&c, &other_fleet),
            FrameAuth::new(&c, &FleetConfig::drone_paper(Variant::Ccg)),
        ] {
            assert_eq!(b.open(Domain::Frame, &sealed), Err(AuthError::BadTag));
        }
        assert_eq!(
            a.open(Domain::Frame, &sealed[..3]),
            Err(AuthError::Truncated(3))
        );
    }
}
