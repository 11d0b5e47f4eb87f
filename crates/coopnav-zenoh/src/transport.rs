//! Zenoh set-up for machines like ours: peer mode, explicit TCP endpoints,
//! multicast and gossip scouting off (multicast discovery on loopback is
//! unreliable, and the defaults would listen on every interface).

use std::sync::mpsc;

use zenoh::qos::CongestionControl;
use zenoh::{Config, Session, Wait};

use crate::error::{Error, Result};

/// `tcp/127.0.0.1:<port>`.
pub fn loopback_endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// A free TCP port on 127.0.0.1 (bound on port 0 and released: another
/// process could take it in between, which on a test machine is unlikely).
///
/// # Errors
/// [`Error::Io`] if no socket can be bound.
pub fn free_port() -> Result<u16> {
    let l = std::net::TcpListener::bind("127.0.0.1:0")?;
    Ok(l.local_addr()?.port())
}

/// `n` distinct free TCP ports on 127.0.0.1 (all bound at once, then
/// released).
///
/// # Errors
/// [`Error::Io`] if no socket can be bound.
pub fn free_ports(n: usize) -> Result<Vec<u16>> {
    let held = (0..n)
        .map(|_| std::net::TcpListener::bind("127.0.0.1:0"))
        .collect::<std::io::Result<Vec<_>>>()?;
    held.iter().map(|l| Ok(l.local_addr()?.port())).collect()
}

fn check_endpoint(e: &str) -> Result<()> {
    let rest = e
        .strip_prefix("tcp/")
        .ok_or_else(|| Error::Args(format!("endpoint `{e}` is not tcp/HOST:PORT")))?;
    let (host, port) = rest
        .rsplit_once(':')
        .ok_or_else(|| Error::Args(format!("endpoint `{e}` has no port")))?;
    if host.is_empty() || port.parse::<u16>().is_err() || e.contains(['"', '\\']) {
        return Err(Error::Args(format!("endpoint `{e}` is not tcp/HOST:PORT")));
    }
    Ok(())
}

/// A peer-mode configuration that listens on `listen` and connects to
/// `connect` (both `tcp/HOST:PORT`), with multicast and gossip scouting off.
///
/// # Errors
/// [`Error::Args`] for a malformed endpoint, [`Error::Zenoh`] if zenoh rejects
/// the configuration.
pub fn peer_config(listen: &[String], connect: &[String]) -> Result<Config> {
    for e in listen.iter().chain(connect) {
        check_endpoint(e)?;
    }
    let json = format!(
        r#"{{ mode: "peer",
            listen: {{ endpoints: {listen:?} }},
            connect: {{ endpoints: {connect:?} }},
            scouting: {{ multicast: {{ enabled: false }}, gossip: {{ enabled: false }} }} }}"#
    );
    Config::from_json5(&json).map_err(Error::zenoh)
}

/// Opens a peer session (see [`peer_config`]).
///
/// # Errors
/// As [`peer_config`], or [`Error::Zenoh`] if the session cannot be opened
/// (a port already taken, say).
pub fn open(listen: &[String], connect: &[String]) -> Result<Session> {
    zenoh::open(peer_config(listen, connect)?)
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
        assert!(peer_config(&["tcp/127.0.0.1:7447".into()], &[]).is_ok());
        assert!(peer_config(&["udp/127.0.0.1:7447".into()], &[]).is_err());
        assert!(peer_config(&[], &["tcp/127.0.0.1".into()]).is_err());
        assert!(peer_config(&[], &["tcp/127.0.0.1:99999".into()]).is_err());
        assert!(peer_config(&[], &["tcp/\"x:1".into()]).is_err());
    }
}
