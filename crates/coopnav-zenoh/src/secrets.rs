//! The fleet key and the mission id of a process: where they come from and
//! how fresh ones are drawn.
//!
//! * The **fleet key** (32 bytes, secret) comes from a file (`--key-file
//!   PATH`, 64 hex digits, mode `0600`) or from the environment
//!   (`COOPNAV_FLEET_KEY`, 64 hex digits), never from the scenario file or
//!   the command line, and is never printed. `launch` draws one per run and
//!   hands it to its children in a private file.
//! * The **mission id** (16 bytes, not secret) is drawn at random when a
//!   mission starts and given to every process (`--mission HEX`); a
//!   recording of one mission never verifies in another.
//!
//! Random bytes come from the operating system ([`rand::rngs::SysRng`]).

use std::path::{Path, PathBuf};

use coopnav::auth::{Credentials, FleetKey, MissionId};
use rand::TryRng;

use crate::error::{Error, Result};

/// The environment variable a fleet key may come from (64 hex digits).
pub const KEY_ENV: &str = "COOPNAV_FLEET_KEY";

/// `N` bytes from the operating system's random source.
///
/// # Errors
/// [`Error::Io`] if the operating system has no randomness to give.
pub fn random_bytes<const N: usize>() -> Result<[u8; N]> {
    let mut b = [0u8; N];
    rand::rngs::SysRng
        .try_fill_bytes(&mut b)
        .map_err(|e| Error::Io(std::io::Error::other(format!("random source: {e}"))))?;
    Ok(b)
}

/// `N` random bytes as `2N` lowercase hex digits.
///
/// # Errors
/// As [`random_bytes`].
pub fn random_hex<const N: usize>() -> Result<String> {
    Ok(random_bytes::<N>()?
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// A fresh fleet key from the operating system's random source.
///
/// # Errors
/// As [`random_bytes`].
pub fn new_fleet_key() -> Result<FleetKey> {
    Ok(FleetKey::from_bytes(random_bytes::<32>()?))
}

/// A fresh mission id from the operating system's random source.
///
/// # Errors
/// As [`random_bytes`].
pub fn new_mission() -> Result<MissionId> {
    Ok(MissionId::from_bytes(random_bytes::<16>()?))
}

/// Writes `key` to a new file `path` of mode `0600` (64 hex digits and a
/// newline).
///
/// # Errors
/// [`Error::Io`] if the file exists or cannot be written.
pub fn write_key_file(path: &Path, key: &FleetKey) -> Result<()> {
    let mut text = key.to_hex();
    text.push('\n');
    crate::pki::write_private(path, text.as_bytes())
}

/// What a fleet member needs besides its configuration: its TLS identity
/// (links) and its credentials (frames and control messages).
#[derive(Debug, Clone)]
pub struct Security {
    /// Its certificate, key and the authority it trusts.
    pub tls: crate::pki::TlsIdentity,
    /// The fleet key and the mission.
    pub credentials: Credentials,
}

/// Where a process takes its credentials from (its command line).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CredentialArgs {
    /// `--key-file PATH`; without it, [`KEY_ENV`].
    pub key_file: Option<PathBuf>,
    /// `--mission HEX`.
    pub mission: Option<String>,
}

impl CredentialArgs {
    /// Reads the key (file, else environment) and parses the mission id.
    ///
    /// # Errors
    /// [`Error::Args`] without a key or a mission id, or for one that does
    /// not parse (the message never contains the key); [`Error::Tls`] for a
    /// key file others may read.
    pub fn load(&self) -> Result<Credentials> {
        let text = match &self.key_file {
            Some(p) => crate::pki::read_private(p)?,
            None => std::env::var(KEY_ENV).map_err(|_| {
                Error::Args(format!(
                    "no fleet key: give --key-file PATH or set {KEY_ENV}"
                ))
            })?,
        };
        let key = FleetKey::from_hex(&text).map_err(|e| Error::Args(format!("fleet key: {e}")))?;
        let mission = self.mission.as_deref().ok_or_else(|| {
            Error::Args("no mission id: give --mission HEX (32 hex digits)".into())
        })?;
        let mission =
            MissionId::from_hex(mission).map_err(|e| Error::Args(format!("--mission: {e}")))?;
        Ok(Credentials { key, mission })
    }

    /// As command-line arguments (the key file's path, never the key).
    pub fn to_args(&self) -> Vec<String> {
        let mut a = Vec::new();
        if let Some(p) = &self.key_file {
            a.extend(["--key-file".to_string(), p.display().to_string()]);
        }
        if let Some(m) = &self.mission {
            a.extend(["--mission".to_string(), m.clone()]);
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_come_from_private_files_and_are_never_shown() {
        let dir = crate::pki::PrivateDir::new("coopnav-secrets-test").unwrap();
        let key = new_fleet_key().unwrap();
        let path = dir.path().join("fleet.key");
        write_key_file(&path, &key).unwrap();
        let mission = new_mission().unwrap();
        let args = CredentialArgs {
            key_file: Some(path.clone()),
            mission: Some(mission.to_hex()),
        };
        let c = args.load().unwrap();
        assert_eq!(c.key.to_hex(), key.to_hex());
        assert_eq!(c.mission, mission);
        assert!(!format!("{c:?}").contains(&key.to_hex()));
        assert!(!args.to_args().concat().contains(&key.to_hex()));
        // Two draws differ.
        assert_ne!(new_mission().unwrap(), mission);
        // A bad mission id or a missing one is an error that names no key.
        let bad = CredentialArgs {
            mission: Some("xyz".into()),
            ..args.clone()
        };
        let e = bad.load().unwrap_err().to_string();
        assert!(e.contains("--mission") && !e.contains(&key.to_hex()), "{e}");
        let none = CredentialArgs {
            mission: None,
            ..args
        };
        assert!(none.load().is_err());
    }
}
