//! Who may connect, publish and subscribe, tried on 127.0.0.1 with Zenoh
//! sessions in this process: a fleet member (the world) and its vehicle 0
//! as `coopnav-zenoh` configures them (QUIC, mutual TLS, the fleet's access
//! control), and attackers: a plain Zenoh client over TCP, a QUIC client
//! whose certificate another authority signed (naming a fleet member), a
//! client with a certificate of the fleet's own authority that names no
//! member, and vehicle 0 publishing on keys that are not its own.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coopnav_zenoh::pki::{Authority, Member, TlsIdentity, common_name};
use coopnav_zenoh::{acl, keys, transport};
use zenoh::{Session, Wait};

const HOUR: Duration = Duration::from_secs(3600);

fn identity(ca: &Authority, name: &str) -> TlsIdentity {
    let leaf = ca.issue(name, &["127.0.0.1".into()], HOUR).unwrap();
    TlsIdentity::from_leaf(&ca.cert_pem(), &leaf, name)
}

/// Samples received per key.
type Seen = Arc<Mutex<BTreeMap<String, usize>>>;

/// Counts what reaches `session` on `key` from *other* sessions.
fn listen(session: &Session, key: &str) -> (Seen, zenoh::pubsub::Subscriber<()>) {
    let seen: Seen = Arc::default();
    let s = Arc::clone(&seen);
    let sub = session
        .declare_subscriber(key)
        .allowed_origin(zenoh::sample::Locality::Remote)
        .callback(move |sample| {
            if let Ok(mut m) = s.lock() {
                *m.entry(sample.key_expr().as_str().to_string()).or_default() += 1;
            }
        })
        .wait()
        .unwrap();
    (seen, sub)
}

fn total(seen: &Seen) -> usize {
    seen.lock().unwrap().values().sum()
}

fn linked(s: &Session) -> bool {
    s.info().peers_zid().wait().next().is_some()
}

/// A plain Zenoh peer (TCP, no certificate) connecting to the fleet's port.
fn plain_tcp_client(port: u16) -> Session {
    let json = format!(
        r#"{{ mode: "peer", listen: {{ endpoints: [] }},
            connect: {{ endpoints: ["tcp/127.0.0.1:{port}"],
                        retry: {{ period_init_ms: 100, period_max_ms: 200 }} }},
            scouting: {{ multicast: {{ enabled: false }}, gossip: {{ enabled: false }} }} }}"#
    );
    zenoh::open(zenoh::Config::from_json5(&json).unwrap())
        .wait()
        .unwrap()
}

/// A QUIC peer with `tls`, no access control of its own.
fn tls_client(endpoint: &str, tls: &TlsIdentity) -> Session {
    let mut c = transport::peer_config(&[], &[endpoint.to_string()], tls, None).unwrap();
    c.insert_json5(
        "connect/retry",
        "{ period_init_ms: 100, period_max_ms: 200 }",
    )
    .unwrap();
    zenoh::open(c).wait().unwrap()
}

#[test]
fn only_fleet_members_connect_publish_or_subscribe() {
    let (fleet, n) = (0, 2);
    let ca = Authority::new("fleet authority", HOUR).unwrap();
    let fleet_acl = acl::fleet_acl(fleet, n);
    let port = transport::free_port().unwrap();
    let endpoint = transport::loopback_endpoint(port);
    // The world, as `coopnav-zenoh world` sets it up, listening.
    let world_tls = identity(&ca, &common_name(fleet, Member::World));
    let world = transport::open(
        std::slice::from_ref(&endpoint),
        &[],
        &world_tls,
        Some(&fleet_acl),
    )
    .unwrap();
    let (world_seen, _w) = listen(&world, &keys::inputs(fleet));
    // Vehicle 0, a member.
    let v0_tls = identity(&ca, &common_name(fleet, Member::Vehicle(0)));
    let v0 = transport::open(
        &[],
        std::slice::from_ref(&endpoint),
        &v0_tls,
        Some(&fleet_acl),
    )
    .unwrap();
    let (v0_seen, _v) = listen(&v0, &keys::sense(fleet, 0));
    // The attackers, each subscribed to everything of every fleet.
    let plain = plain_tcp_client(port);
    let rogue_ca = Authority::new("rogue authority", HOUR).unwrap();
    let rogue = tls_client(
        &endpoint,
        &identity(&rogue_ca, &common_name(fleet, Member::Vehicle(1))),
    );
    let stranger = tls_client(&endpoint, &identity(&ca, "stranger.fleet-0.coopnav"));
    let attackers = [
        ("plain TCP", &plain),
        ("rogue authority", &rogue),
        ("stranger", &stranger),
    ];
    let subs: Vec<_> = attackers
        .iter()
        .map(|(name, s)| (*name, listen(s, "coopnav/**")))
        .collect();
    let deadline = Instant::now() + Duration::from_secs(20);
    let put = |s: &Session, key: &str| s.put(key, vec![1u8, 2, 3]).wait().unwrap();
    // Everyone publishes until the members have heard each other, then
    // two seconds more.
    let mut heard_since: Option<Instant> = None;
    loop {
        put(&world, &keys::sense(fleet, 0));
        put(&v0, &keys::input(fleet, 0));
        // Vehicle 0 on keys that are not its own: vehicle 1's reports and
        // the world's slot messages.
        put(&v0, &keys::input(fleet, 1));
        put(&v0, &keys::sense(fleet, 1));
        for (_, s) in &attackers {
            put(s, &keys::input(fleet, 1));
            put(s, &keys::sense(fleet, 0));
            put(s, &keys::frame(fleet, 1));
        }
        std::thread::sleep(Duration::from_millis(20));
        let members_hear = total(&v0_seen) >= 3 && total(&world_seen) >= 3;
        match heard_since {
            None if members_hear => heard_since = Some(Instant::now()),
            Some(t) if t.elapsed() > Duration::from_secs(2) => break,
            _ => {}
        }
        assert!(
            Instant::now() < deadline,
            "the members never heard each other: world {:?}, vehicle 0 {:?}",
            world_seen.lock().unwrap(),
            v0_seen.lock().unwrap()
        );
    }
    // The world took vehicle 0's reports on its own key only, nothing of
    // the attackers; vehicle 0 the world's slot messages only.
    let from_world: Vec<String> = world_seen.lock().unwrap().keys().cloned().collect();
    assert_eq!(from_world, vec![keys::input(fleet, 0)]);
    let at_v0: Vec<String> = v0_seen.lock().unwrap().keys().cloned().collect();
    assert_eq!(at_v0, vec![keys::sense(fleet, 0)]);
    // No attacker received anything.
    for (name, (seen, _)) in &subs {
        assert_eq!(total(seen), 0, "{name} received {:?}", seen.lock().unwrap());
    }
    // Without a certificate of the fleet's authority no link comes up at
    // all; with one that names no member the link is up and the access
    // control drops everything on it.
    assert!(!linked(&plain), "a plain TCP client got a link");
    assert!(!linked(&rogue), "a client of another authority got a link");
    assert!(linked(&stranger), "the stranger's TLS link did not come up");
}

/// `provision` writes a fleet's files; a world started from them takes the
/// fleet key from the environment, refuses a malformed one, and never
/// prints either.
#[test]
fn provisioned_files_and_a_key_from_the_environment_start_a_world() {
    let dir = std::env::temp_dir().join(format!("coopnav-provision-{}", std::process::id()));
    let exe = env!("CARGO_BIN_EXE_coopnav-zenoh");
    let out = std::process::Command::new(exe)
        .args(["provision", "--fleet-id", "0", "--vehicles", "2"])
        .args(["--host", "world=127.0.0.1", "--dir", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let key = std::fs::read_to_string(dir.join("fleet.key")).unwrap();
    let key = key.trim();
    assert_eq!(key.len(), 64);
    let world = |key: &str| {
        let mission = "00112233445566778899aabbccddeeff";
        let port = transport::free_port().unwrap();
        let file = |f: &str| dir.join(f).to_str().unwrap().to_string();
        std::process::Command::new(exe)
            .args(["world", "--config", "auv", "--join-timeout", "0.2"])
            .args(["--listen", &transport::loopback_endpoint(port)])
            .args(["--tls-ca", &file("ca.pem")])
            .args(["--tls-cert", &file("world.fleet-0.coopnav.pem")])
            .args(["--tls-key", &file("world.fleet-0.coopnav.key")])
            .args(["--mission", mission])
            .env("COOPNAV_FLEET_KEY", key)
            .output()
            .unwrap()
    };
    let text = |o: &std::process::Output| {
        format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    };
    // A good key: the world gets ready, then no vehicle comes.
    let good = world(key);
    let t = text(&good);
    assert!(
        t.contains("ready") && t.contains("no vehicle said hello"),
        "{t}"
    );
    assert!(!t.contains(key), "the key was printed: {t}");
    // A key that is not 64 hex digits: refused before anything starts.
    let bad = format!("{}zz", &key[..62]);
    let refused = world(&bad);
    let t = text(&refused);
    assert!(!refused.status.success() && t.contains("fleet key"), "{t}");
    assert!(!t.contains(&bad[..20]), "the key was printed: {t}");
    let _ = std::fs::remove_dir_all(&dir);
}
