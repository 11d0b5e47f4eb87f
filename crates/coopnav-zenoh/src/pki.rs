//! The fleet's certificates: a certificate authority, one leaf certificate
//! per fleet member, their names, and the private files they live in.
//!
//! Every Zenoh link of the fleet is mutual TLS ([`crate::transport`]): both
//! ends present a certificate signed by the fleet's authority, and Zenoh's
//! access control ([`crate::acl`]) names the members by their certificates'
//! common names ([`common_name`]). `launch` makes an authority and every
//! member's certificate in a private directory for a local run
//! ([`provision`]); real machines get theirs as `docs/deployment.md` says.
//!
//! Keys are ECDSA P-256, drawn by `ring` through `rcgen`. A private key is
//! only ever written to a file created with mode `0600` in a directory of
//! mode `0700`, and a process refuses a key file that others may read
//! ([`TlsIdentity::load`]).

use std::fs::{DirBuilder, OpenOptions};
use std::io::Write;
use std::os::unix::fs::{DirBuilderExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::time::Duration;

use rcgen::{
    BasicConstraints, CertificateParams, CertifiedIssuer, DnType, ExtendedKeyUsagePurpose, IsCa,
    KeyPair, KeyUsagePurpose,
};

use crate::error::{Error, Result};

/// A member of a fleet: the world (the simulation's truth and clock) or a
/// vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Member {
    /// The world process.
    World,
    /// Vehicle `i` (0-based).
    Vehicle(usize),
}

/// The certificate common name of `member` of fleet `fleet`:
/// `world.fleet-F.coopnav` or `vehicle-I.fleet-F.coopnav`. The access
/// control of every process grants each name exactly the keys of its role.
pub fn common_name(fleet: u64, member: Member) -> String {
    match member {
        Member::World => format!("world.fleet-{fleet}.coopnav"),
        Member::Vehicle(i) => format!("vehicle-{i}.fleet-{fleet}.coopnav"),
    }
}

fn pki_error(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Tls(format!("{what}: {e}"))
}

/// A leaf certificate and its private key, both PEM. The key is never
/// printed ([`std::fmt::Debug`] shows the certificate only).
#[derive(Clone)]
pub struct Leaf {
    /// The certificate, PEM.
    pub cert_pem: String,
    /// The private key, PKCS#8 PEM.
    pub key_pem: String,
}

impl std::fmt::Debug for Leaf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Leaf")
            .field("cert_pem", &self.cert_pem)
            .field("key_pem", &"<redacted>")
            .finish()
    }
}

/// A certificate authority held in memory.
pub struct Authority {
    issuer: CertifiedIssuer<'static, KeyPair>,
}

impl std::fmt::Debug for Authority {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Authority(<redacted>)")
    }
}

/// Validity of the certificates made here: from an hour ago (clock skew)
/// for `lifetime`.
fn validity(params: &mut CertificateParams, lifetime: Duration) {
    let now = time::OffsetDateTime::now_utc();
    params.not_before = now - time::Duration::hours(1);
    params.not_after = now + lifetime;
}

impl Authority {
    /// A fresh authority named `name`, valid for `lifetime`.
    ///
    /// # Errors
    /// [`Error::Tls`] if a key cannot be drawn or the certificate built.
    pub fn new(name: &str, lifetime: Duration) -> Result<Authority> {
        let mut params = CertificateParams::default();
        params.distinguished_name = rcgen::DistinguishedName::new();
        params
            .distinguished_name
            .push(DnType::CommonName, name.to_string());
        params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
        params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
        validity(&mut params, lifetime);
        let key = KeyPair::generate_for(&rcgen::PKCS_ECDSA_P256_SHA256)
            .map_err(|e| pki_error("certificate authority key", e))?;
        let issuer = CertifiedIssuer::self_signed(params, key)
            .map_err(|e| pki_error("certificate authority", e))?;
        Ok(Authority { issuer })
    }

    /// The authority's certificate, PEM (what every member trusts).
    pub fn cert_pem(&self) -> String {
        self.issuer.pem()
    }

    /// The authority's private key, PKCS#8 PEM (to keep offline).
    pub fn key_pem(&self) -> String {
        self.issuer.key().serialize_pem()
    }

    /// A leaf certificate for `common_name`, usable by a TLS server and a
    /// client, valid for `lifetime`, for the host names or IP addresses
    /// `hosts` (what the other members put in their `quic/HOST:PORT`
    /// endpoints: the name is checked on connect).
    ///
    /// # Errors
    /// [`Error::Tls`] for a host that is neither a DNS name nor an IP
    /// address, or if the key or certificate cannot be made.
    pub fn issue(&self, common_name: &str, hosts: &[String], lifetime: Duration) -> Result<Leaf> {
        if let Some(bad) = hosts.iter().find(|h| !valid_host(h)) {
            return Err(Error::Tls(format!(
                "`{bad}` is neither a DNS name nor an IP address"
            )));
        }
        let mut params = CertificateParams::new(hosts.to_vec())
            .map_err(|e| pki_error(&format!("host names {hosts:?}"), e))?;
        params.distinguished_name = rcgen::DistinguishedName::new();
        params
            .distinguished_name
            .push(DnType::CommonName, common_name.to_string());
        params.is_ca = IsCa::ExplicitNoCa;
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        params.use_authority_key_identifier_extension = true;
        validity(&mut params, lifetime);
        let key = KeyPair::generate_for(&rcgen::PKCS_ECDSA_P256_SHA256)
            .map_err(|e| pki_error("leaf key", e))?;
        let cert = params
            .signed_by(&key, &self.issuer)
            .map_err(|e| pki_error(&format!("certificate of {common_name}"), e))?;
        Ok(Leaf {
            cert_pem: cert.pem(),
            key_pem: key.serialize_pem(),
        })
    }
}

/// Whether `h` is an IP address or a DNS name (labels of 1–63 letters,
/// digits and inner hyphens, 253 characters at most).
fn valid_host(h: &str) -> bool {
    if h.parse::<std::net::IpAddr>().is_ok() {
        return true;
    }
    let label = |l: &str| {
        (1..=63).contains(&l.len())
            && l.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-')
            && !l.starts_with('-')
            && !l.ends_with('-')
    };
    !h.is_empty() && h.len() <= 253 && h.split('.').all(label)
}

/// Creates directory `path` with mode `0700` (only this user may enter it).
///
/// # Errors
/// [`Error::Io`] if it exists or cannot be created.
pub fn create_private_dir(path: &Path) -> Result<()> {
    DirBuilder::new().mode(0o700).create(path)?;
    Ok(())
}

/// Writes `contents` to a new file `path` created with mode `0600`.
///
/// # Errors
/// [`Error::Io`] if the file exists or cannot be written.
pub fn write_private(path: &Path, contents: &[u8]) -> Result<()> {
    let mut f = OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)?;
    f.write_all(contents)?;
    f.sync_all()?;
    Ok(())
}

/// Reads a secret file (a private key, the fleet key), refusing one that
/// the group or others may read or write, as `ssh` does.
///
/// # Errors
/// [`Error::Tls`] for such a file, [`Error::Io`] if it cannot be read.
pub fn read_private(path: &Path) -> Result<String> {
    let mode = std::fs::metadata(path)?.permissions().mode();
    if mode & 0o077 != 0 {
        return Err(Error::Tls(format!(
            "{} is accessible to others (mode {:o}): make it 0600",
            path.display(),
            mode & 0o777
        )));
    }
    Ok(std::fs::read_to_string(path)?)
}

/// A private directory that is removed (with everything in it) when dropped:
/// `launch`'s certificates and fleet key for one local run.
#[derive(Debug)]
pub struct PrivateDir {
    path: PathBuf,
}

impl PrivateDir {
    /// A new directory of mode `0700` in the system's temporary directory,
    /// with a random name.
    ///
    /// # Errors
    /// [`Error::Io`] if it cannot be created or no random name drawn.
    pub fn new(prefix: &str) -> Result<PrivateDir> {
        let tag = crate::secrets::random_hex::<8>()?;
        let path = std::env::temp_dir().join(format!("{prefix}-{}-{tag}", std::process::id()));
        create_private_dir(&path)?;
        Ok(PrivateDir { path })
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for PrivateDir {
    fn drop(&mut self) {
        // Best effort: a directory already gone is fine.
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

/// Where a member's TLS files are: the authority's certificate, its own
/// certificate and its private key (PEM files).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsFiles {
    /// The fleet authority's certificate (`--tls-ca`).
    pub ca: PathBuf,
    /// The member's certificate (`--tls-cert`).
    pub cert: PathBuf,
    /// The member's private key (`--tls-key`, mode `0600`).
    pub key: PathBuf,
}

impl TlsFiles {
    /// The files of `member` in a directory written by [`provision`].
    pub fn in_dir(dir: &Path, fleet: u64, member: Member) -> TlsFiles {
        let name = common_name(fleet, member);
        TlsFiles {
            ca: dir.join("ca.pem"),
            cert: dir.join(format!("{name}.pem")),
            key: dir.join(format!("{name}.key")),
        }
    }

    /// As command-line arguments.
    pub fn to_args(&self) -> Vec<String> {
        vec![
            "--tls-ca".into(),
            self.ca.display().to_string(),
            "--tls-cert".into(),
            self.cert.display().to_string(),
            "--tls-key".into(),
            self.key.display().to_string(),
        ]
    }
}

/// A member's TLS identity in memory: what its Zenoh session presents and
/// trusts. The private key is never printed.
#[derive(Clone)]
pub struct TlsIdentity {
    /// The fleet authority's certificate, PEM.
    pub ca_pem: String,
    /// The member's certificate, PEM.
    pub cert_pem: String,
    /// The member's private key, PEM.
    pub key_pem: String,
    /// Its certificate's common name.
    pub common_name: String,
}

impl std::fmt::Debug for TlsIdentity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TlsIdentity")
            .field("common_name", &self.common_name)
            .finish_non_exhaustive()
    }
}

/// The common name of the first certificate in `pem`, checking that it is
/// valid now.
fn certificate_name(pem: &str, what: &Path) -> Result<String> {
    let bad = |e: String| Error::Tls(format!("{}: {e}", what.display()));
    let (_, parsed) =
        x509_parser::pem::parse_x509_pem(pem.as_bytes()).map_err(|e| bad(e.to_string()))?;
    let cert = parsed.parse_x509().map_err(|e| bad(e.to_string()))?;
    if !cert.validity().is_valid() {
        return Err(bad(format!(
            "certificate not valid now (valid {} to {})",
            cert.validity().not_before,
            cert.validity().not_after
        )));
    }
    let cn = cert
        .subject()
        .iter_common_name()
        .next()
        .and_then(|a| a.as_str().ok())
        .ok_or_else(|| bad("certificate has no common name".into()))?;
    Ok(cn.to_string())
}

impl TlsIdentity {
    /// Reads `files`, checking that the key file is private, that the
    /// certificate is valid now and that its common name is `expected`
    /// (the member this process is started as).
    ///
    /// # Errors
    /// [`Error::Tls`] for a key file others may read, a certificate not
    /// valid now or of another member; [`Error::Io`] for a missing file.
    pub fn load(files: &TlsFiles, expected: &str) -> Result<TlsIdentity> {
        let ca_pem = std::fs::read_to_string(&files.ca)?;
        let cert_pem = std::fs::read_to_string(&files.cert)?;
        let key_pem = read_private(&files.key)?;
        certificate_name(&ca_pem, &files.ca)?;
        let common_name = certificate_name(&cert_pem, &files.cert)?;
        if common_name != expected {
            return Err(Error::Tls(format!(
                "{} is the certificate of `{common_name}`, this process is `{expected}` \
                 (check --id, --fleet-id and --tls-cert)",
                files.cert.display()
            )));
        }
        Ok(TlsIdentity {
            ca_pem,
            cert_pem,
            key_pem,
            common_name,
        })
    }

    /// Reads `files` as [`TlsIdentity::load`] does, whatever member the
    /// certificate names (for the tests' and the intruder's processes).
    ///
    /// # Errors
    /// As [`TlsIdentity::load`].
    pub fn load_any(files: &TlsFiles) -> Result<TlsIdentity> {
        let cert_pem = std::fs::read_to_string(&files.cert)?;
        let name = certificate_name(&cert_pem, &files.cert)?;
        TlsIdentity::load(files, &name)
    }

    /// An identity from a certificate made in memory, trusting `ca_pem`.
    pub fn from_leaf(ca_pem: &str, leaf: &Leaf, common_name: &str) -> TlsIdentity {
        TlsIdentity {
            ca_pem: ca_pem.to_string(),
            cert_pem: leaf.cert_pem.clone(),
            key_pem: leaf.key_pem.clone(),
            common_name: common_name.to_string(),
        }
    }
}

/// Writes a fleet's authority certificate (`ca.pem`) and a certificate and
/// key for the world and each of `n` vehicles (`<common name>.pem`,
/// `<common name>.key`, mode `0600`) into `dir`, every leaf for the hosts
/// `hosts(member)`. The authority's key is not written; the authority is
/// returned (to sign more, or to write its key where the caller wants it).
///
/// # Errors
/// As [`Authority::issue`] and [`write_private`].
pub fn provision(
    dir: &Path,
    fleet: u64,
    n: usize,
    lifetime: Duration,
    hosts: &dyn Fn(Member) -> Vec<String>,
) -> Result<Authority> {
    let ca = Authority::new(&format!("coopnav fleet {fleet} authority"), lifetime)?;
    write_private(&dir.join("ca.pem"), ca.cert_pem().as_bytes())?;
    let members = std::iter::once(Member::World).chain((0..n).map(Member::Vehicle));
    for m in members {
        let name = common_name(fleet, m);
        let leaf = ca.issue(&name, &hosts(m), lifetime)?;
        let files = TlsFiles::in_dir(dir, fleet, m);
        write_private(&files.cert, leaf.cert_pem.as_bytes())?;
        write_private(&files.key, leaf.key_pem.as_bytes())?;
    }
    Ok(ca)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn provisioned_files_are_private_and_load_as_their_member() {
        let dir = PrivateDir::new("coopnav-pki-test").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(dir.path()), 0o700);
        let local = |_: Member| vec!["127.0.0.1".to_string()];
        provision(dir.path(), 7, 2, Duration::from_secs(3600), &local).unwrap();
        let files = TlsFiles::in_dir(dir.path(), 7, Member::Vehicle(1));
        assert_eq!(mode(&files.key), 0o600);
        let id = TlsIdentity::load(&files, "vehicle-1.fleet-7.coopnav").unwrap();
        assert_eq!(id.common_name, "vehicle-1.fleet-7.coopnav");
        assert!(!format!("{id:?}").contains("PRIVATE"));
        // Started as another member: refused.
        assert!(TlsIdentity::load(&files, "vehicle-0.fleet-7.coopnav").is_err());
        // A key file others may read: refused.
        std::fs::set_permissions(&files.key, std::fs::Permissions::from_mode(0o644)).unwrap();
        let e = TlsIdentity::load(&files, "vehicle-1.fleet-7.coopnav").unwrap_err();
        assert!(e.to_string().contains("0600"), "{e}");
        // Files are never overwritten.
        assert!(write_private(&files.cert, b"x").is_err());
    }

    #[test]
    fn leaves_carry_their_names_and_hosts() {
        let ca = Authority::new("test authority", Duration::from_secs(60)).unwrap();
        let leaf = ca
            .issue(
                "vehicle-0.fleet-0.coopnav",
                &["127.0.0.1".into(), "v0.example".into()],
                Duration::from_secs(60),
            )
            .unwrap();
        assert!(!format!("{leaf:?}").contains("PRIVATE KEY"));
        let name = certificate_name(&leaf.cert_pem, Path::new("leaf")).unwrap();
        assert_eq!(name, "vehicle-0.fleet-0.coopnav");
        for bad in ["not a host!", "", "a..b", "-a.b", "a/b"] {
            assert!(
                ca.issue("x", &[bad.into()], Duration::from_secs(60))
                    .is_err(),
                "{bad}"
            );
        }
        assert!(valid_host("::1") && valid_host("v-3.fleet.example"));
    }
}
