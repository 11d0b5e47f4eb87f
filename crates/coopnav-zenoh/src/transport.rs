//! Zenoh set-up for machines like ours: peer mode, explicit QUIC endpoints,
//! multicast and gossip scouting off (multicast discovery on loopback is
//! unreliable, and the defaults would listen on every interface).
//!
//! # Every link is mutual TLS
//! Endpoints are `quic/HOST:PORT` only (`zenoh` is built with
//! `transport_quic` alone): QUIC carries TLS 1.3 in its handshake. Both
//! ends of a link present a certificate signed by the fleet's authority and
//! check the other's (`enable_mtls`); a connecting end also checks that the
//! listener's certificate names the host it dialled
//! (`verify_name_on_connect`), and a link is closed when a certificate on it
//! expires (`close_link_on_expiration`). The certificates are passed in
//! memory (`*_base64`), never in a configuration file. On top, every
//! process runs the fleet's access control ([`crate::acl`]).
//!
//! Why not TLS over TCP (`tls/…`, Zenoh's `transport_tls`, with the same
//! settings): its link in zenoh 1.10.2 reads and writes one rustls stream
//! from two tasks at once through an `UnsafeCell` (a data race, reported
//! upstream as eclipse-zenoh/zenoh#2557); on this machine under load it lost
//! frames silently and once crashed a vehicle process with SIGSEGV in
//! Zenoh's transmit thread, where plain TCP lost nothing
//! (`docs/performance.md`, "Zenoh transport"). QUIC's link keeps the send
//! and receive streams apart. [`SCHEME`] is the one place to change back
//! once that is fixed.

use std::sync::mpsc;

use base64::Engine;
use zenoh::qos::CongestionControl;
use zenoh::{Config, Session, Wait};

use crate::error::{Error, Result};
use crate::pki::TlsIdentity;

/// The link protocol of every endpoint: QUIC (UDP), with TLS 1.3.
pub const SCHEME: &str = "quic";

/// `quic/127.0.0.1:<port>`.
pub fn loopback_endpoint(port: u16) -> String {
    format!("{SCHEME}/127.0.0.1:{port}")
}

/// A free UDP port on 127.0.0.1 (bound on port 0 and released: another
/// process could take it in between, which on a test machine is unlikely).
///
/// # Errors
/// [`Error::Io`] if no socket can be bound.
pub fn free_port() -> Result<u16> {
    Ok(free_ports(1)?[0])
}

/// `n` distinct free UDP ports on 127.0.0.1 (all bound at once, then
/// released).
///
/// # Errors
/// [`Error::Io`] if no socket can be bound.
pub fn free_ports(n: usize) -> Result<Vec<u16>> {
    let held = (0..n)
        .map(|_| std::net::UdpSocket::bind("127.0.0.1:0"))
        .collect::<std::io::Result<Vec<_>>>()?;
    held.iter().map(|l| Ok(l.local_addr()?.port())).collect()
}

fn check_endpoint(e: &str) -> Result<()> {
    let bad = || Error::Args(format!("endpoint `{e}` is not {SCHEME}/HOST:PORT"));
    let rest = e
        .strip_prefix(SCHEME)
        .and_then(|r| r.strip_prefix('/'))
        .ok_or_else(bad)?;
    let (host, port) = rest.rsplit_once(':').ok_or_else(bad)?;
    if host.is_empty() || port.parse::<u16>().is_err() || e.contains(['"', '\\', '#', '?']) {
        return Err(bad());
    }
    Ok(())
}

fn base64_of(pem: &str) -> String {
    base64::engine::general_purpose::STANDARD.encode(pem)
}

/// A peer-mode configuration that listens on `listen` and connects to
/// `connect` (both `quic/HOST:PORT`), with multicast and gossip scouting off,
/// mutual TLS with `tls` on every link and the access control `acl` (a
/// Zenoh `access_control` section, [`crate::acl::fleet_acl`]; `None` only
/// for the tests' attackers).
///
/// # Errors
/// [`Error::Args`] for a malformed endpoint, [`Error::Zenoh`] if zenoh rejects
/// the configuration (the message never contains a key).
pub fn peer_config(
    listen: &[String],
    connect: &[String],
    tls: &TlsIdentity,
    acl: Option<&serde_json::Value>,
) -> Result<Config> {
    for e in listen.iter().chain(connect) {
        check_endpoint(e)?;
    }
    let plain = serde_json::json!({
        "mode": "peer",
        "listen": { "endpoints": listen },
        "connect": { "endpoints": connect },
        "scouting": { "multicast": { "enabled": false }, "gossip": { "enabled": false } },
        "access_control": acl.cloned().unwrap_or_else(|| serde_json::json!({ "enabled": false })),
    });
    let mut config = Config::from_json5(&plain.to_string()).map_err(Error::zenoh)?;
    // JSON5 values; base64 needs no escaping inside a string.
    let b64 = |pem: &str| format!("\"{}\"", base64_of(pem));
    let settings = [
        ("enable_mtls", "true".to_string()),
        ("verify_name_on_connect", "true".to_string()),
        ("close_link_on_expiration", "true".to_string()),
        ("root_ca_certificate_base64", b64(&tls.ca_pem)),
        ("listen_certificate_base64", b64(&tls.cert_pem)),
        ("listen_private_key_base64", b64(&tls.key_pem)),
        ("connect_certificate_base64", b64(&tls.cert_pem)),
        ("connect_private_key_base64", b64(&tls.key_pem)),
    ];
    for (key, value) in settings {
        config
            .insert_json5(&format!("transport/link/tls/{key}"), &value)
            // Zenoh's message names the setting, not its value.
            .map_err(|e| Error::Zenoh(format!("transport/link/tls/{key}: {e}")))?;
    }
    Ok(config)
}

/// Opens a peer session (see [`peer_config`]).
///
/// # Errors
/// As [`peer_config`], or [`Error::Zenoh`] if the session cannot be opened
/// (a port already taken, say).
pub fn open(
    listen: &[String],
    connect: &[String],
    tls: &TlsIdentity,
    acl: Option<&serde_json::Value>,
) -> Result<Session> {
    zenoh::open(peer_config(listen, connect, tls, acl)?)
        .wait()
        .map_err(Error::zenoh)
}

/// Publishes `bytes` on `key`, reliably and blocking rather than dropping
/// under congestion. Returns the number of payload bytes.
///
/// # Errors
/// [`Error::Zenoh`] if zenoh refuses.
pub fn put(session: &Session, key: &str, bytes: Vec<u8>) -> Result<usize> {
    let n = bytes.len();
    session
        .put(key, bytes)
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(Error::zenoh)?;
    Ok(n)
}

/// A sample as it arrived: its key and payload.
#[derive(Debug, Clone)]
pub struct Received {
    /// The key expression it was published on.
    pub key: String,
    /// The payload.
    pub bytes: Vec<u8>,
}

/// Subscribes to `key` and forwards every sample into `tx`. Keep the returned
/// subscriber alive for as long as samples are wanted.
///
/// # Errors
/// [`Error::Zenoh`] if the subscriber cannot be declared.
pub fn subscribe(
    session: &Session,
    key: &str,
    tx: mpsc::Sender<Received>,
) -> Result<zenoh::pubsub::Subscriber<()>> {
    session
        .declare_subscriber(key)
        .callback(move |s| {
            // A closed receiver means the owner is shutting down: drop the sample.
            let _ = tx.send(Received {
                key: s.key_expr().as_str().to_string(),
                bytes: s.payload().to_bytes().into_owned(),
            });
        })
        .wait()
        .map_err(Error::zenoh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_are_checked() {
        let ca = crate::pki::Authority::new("test", std::time::Duration::from_secs(60)).unwrap();
        let leaf = ca
            .issue(
                "w",
                &["127.0.0.1".into()],
                std::time::Duration::from_secs(60),
            )
            .unwrap();
        let tls = TlsIdentity::from_leaf(&ca.cert_pem(), &leaf, "w");
        let acl = crate::acl::fleet_acl(0, 2);
        let config = |l: &[&str], c: &[&str]| {
            let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
            peer_config(&s(l), &s(c), &tls, Some(&acl))
        };
        let c = config(&["quic/127.0.0.1:7447"], &[]).unwrap();
        // The private key is not in what the configuration shows.
        let secret = &base64_of(&leaf.key_pem)[40..80];
        assert!(!format!("{c:?}").contains(secret) && !c.to_string().contains(secret));
        assert!(config(&["quic/host.example:7447"], &[]).is_ok());
        assert!(config(&["tcp/127.0.0.1:7447"], &[]).is_err());
        assert!(config(&["tls/127.0.0.1:7447"], &[]).is_err());
        assert!(config(&["udp/127.0.0.1:7447"], &[]).is_err());
        assert!(config(&[], &["quic/127.0.0.1"]).is_err());
        assert!(config(&[], &["quic/127.0.0.1:99999"]).is_err());
        assert!(config(&[], &["quic/\"x:1"]).is_err());
    }
}
