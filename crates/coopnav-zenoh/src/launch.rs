//! `launch`: the world and one process per vehicle, on 127.0.0.1, with a
//! certificate authority, certificates, a fleet key and a mission id made
//! for the run.
//!
//! Before it starts anything, `launch` makes in a private directory (mode
//! `0700`, removed when it ends; [`crate::pki::PrivateDir`]) a certificate
//! authority and one certificate and key per vehicle and for the world
//! (`rcgen`, [`crate::pki::provision`]; the authority's key stays in
//! memory), and a random 32-byte fleet key (`fleet.key`, mode `0600`). It
//! draws a random mission id. Every child gets the paths of its own
//! certificate and key, of the authority's certificate and of the key file,
//! and the mission id, on its command line: the key itself is never on a
//! command line, in the environment or in a log.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::exit::Exit;
use crate::options::{Resolved, RunOptions, parse_restart};
use crate::pki::{self, Member, PrivateDir, TlsFiles};
use crate::secrets::{self, CredentialArgs};
use crate::{stop, transport};

/// An attacker `launch` can start next to the fleet ([`intruder_args`]); each
/// holds a certificate of the fleet's authority, so that its links come up
/// and what stops it is the access control or the tags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intruder {
    /// Vehicle 0's certificate and a fleet key of its own: it publishes
    /// frames of this fleet's configuration, sealed under its key, on
    /// vehicle 0's frame key. Every node rejects them frame by frame.
    WrongKey,
    /// The world's certificate and no fleet key: it publishes the unsealed
    /// end message of the first slice (`c7 03 02`) and an end sealed under a
    /// key of its own on the last vehicle's sense key. The vehicle drops
    /// them and runs on.
    ForgedEnd,
    /// A certificate of the same authority naming vehicle 0 of fleet
    /// `F` (another fleet of the same operator) and this fleet's key: it
    /// publishes its frames on this fleet's frame keys and subscribes to
    /// `coopnav/**`. The access control lets nothing through either way.
    OtherFleet(u64),
}

impl std::str::FromStr for Intruder {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Intruder, String> {
        match s {
            "wrong-key" => Ok(Intruder::WrongKey),
            "forged-end" => Ok(Intruder::ForgedEnd),
            _ => s
                .strip_prefix("other-fleet:")
                .and_then(|f| f.parse().ok())
                .map(Intruder::OtherFleet)
                .ok_or_else(|| format!("`{s}`: wrong-key, forged-end or other-fleet:F")),
        }
    }
}

/// What `launch` does besides the run options.
#[derive(Debug, Clone, Default)]
pub struct LaunchOptions {
    /// The run.
    pub run: RunOptions,
    /// Vehicles not to start (a vehicle that never starts).
    pub skip: Vec<usize>,
    /// Passed to the world: per-slot JSON lines.
    pub log: Option<PathBuf>,
    /// Passed to the world: the summary as JSON.
    pub summary: Option<PathBuf>,
    /// Passed to the world: the run as `scenarios run` records it, as JSON.
    pub result: Option<PathBuf>,
    /// Passed to the world (`--join-timeout`, seconds).
    pub join_timeout_s: Option<f64>,
    /// Passed to the world (`--slot-timeout`, seconds).
    pub slot_timeout_s: Option<f64>,
    /// Passed to the world (`--check-every`).
    pub check_every: Option<u64>,
    /// Also start an intruder.
    pub intruder: Option<Intruder>,
    /// Vehicles started with another `n_max` (`(vehicle, n_max)`): a
    /// misconfigured vehicle, which the world refuses.
    pub misconfigured: Vec<(usize, usize)>,
    /// No per-slot progress lines from the world.
    pub quiet: bool,
    /// Real-time slots instead of lock-step.
    pub realtime: bool,
    /// Every vehicle on its own clock: `launch` picks the mission start
    /// [`CLOCKED_LEAD`] ahead and passes it (`--start-at`) to every
    /// process; the world publishes the sensor readings and applies the
    /// commands as one participant.
    pub clocked: bool,
    /// Passed to the world (`--restart I:DOWN:UP`): `launch` kills vehicle
    /// `I` with SIGKILL when the world says `@kill I` and starts it again
    /// with `--join` when it says `@start I`.
    pub restarts: Vec<String>,
}

/// How far ahead of `launch` a clocked mission starts: time for the world
/// and the vehicles to start, connect and mesh on 127.0.0.1.
pub const CLOCKED_LEAD: Duration = Duration::from_secs(4);

fn kill(mut c: Child) {
    // The child may have exited already: both calls then fail harmlessly.
    let _ = c.kill();
    let _ = c.wait();
}

/// How long the certificates of a local run are valid.
const LOCAL_LIFETIME: Duration = Duration::from_secs(24 * 3600);

/// The host names every certificate of a local run is valid for.
fn local_hosts(_: Member) -> Vec<String> {
    vec!["127.0.0.1".into(), "localhost".into()]
}

/// What an intruder holds and how it is started: its certificate files,
/// its credentials and its arguments (without `--connect`).
fn intruder_setup(
    dir: &Path,
    ca: &pki::Authority,
    run: &RunOptions,
    n: usize,
    mission: &str,
    intruder: Intruder,
) -> Result<Vec<String>> {
    let fleet = run.fleet_id;
    let own_key = dir.join("intruder-fleet.key");
    secrets::write_key_file(&own_key, &secrets::new_fleet_key()?)?;
    let creds = |key: PathBuf| CredentialArgs {
        key_file: Some(key),
        mission: Some(mission.to_string()),
    };
    let mut args = vec!["intrude".to_string()];
    match intruder {
        Intruder::WrongKey => {
            args.extend(run.to_args());
            args.extend(TlsFiles::in_dir(dir, fleet, Member::Vehicle(0)).to_args());
            args.extend(creds(own_key).to_args());
            args.extend([
                "--mode".into(),
                "frames".into(),
                "--as-vehicle".into(),
                "0".into(),
            ]);
        }
        Intruder::ForgedEnd => {
            args.extend(run.to_args());
            args.extend(TlsFiles::in_dir(dir, fleet, Member::World).to_args());
            args.extend(creds(own_key).to_args());
            let last = n.saturating_sub(1).to_string();
            args.extend(["--mode".into(), "end".into(), "--as-vehicle".into(), last]);
        }
        Intruder::OtherFleet(other) => {
            let name = pki::common_name(other, Member::Vehicle(0));
            let leaf = ca.issue(&name, &local_hosts(Member::Vehicle(0)), LOCAL_LIFETIME)?;
            let files = TlsFiles {
                ca: dir.join("ca.pem"),
                cert: dir.join("intruder.pem"),
                key: dir.join("intruder.key"),
            };
            pki::write_private(&files.cert, leaf.cert_pem.as_bytes())?;
            pki::write_private(&files.key, leaf.key_pem.as_bytes())?;
            let foreign = RunOptions {
                fleet_id: other,
                ..run.clone()
            };
            args.extend(foreign.to_args());
            args.extend(files.to_args());
            args.extend(creds(dir.join("fleet.key")).to_args());
            args.extend([
                "--mode".into(),
                "frames".into(),
                "--as-vehicle".into(),
                "0".into(),
            ]);
            args.push("--blocked".into());
        }
    }
    args.extend([
        "--target-fleet".to_string(),
        fleet.to_string(),
        "--duration".into(),
        "3600".into(),
    ]);
    Ok(args)
}

/// The command line of an intruder of `run` connected to `endpoints` (the
/// world and every vehicle: Zenoh peers do not forward for each other, so
/// a rogue node reaches the processes it has a link to). Makes what it
/// holds in `dir` (a certificate of `ca`, a key of its own).
///
/// # Errors
/// As [`pki::Authority::issue`] and [`pki::write_private`].
pub fn intruder_args(
    dir: &Path,
    ca: &pki::Authority,
    run: &RunOptions,
    n: usize,
    mission: &str,
    intruder: Intruder,
    endpoints: &[String],
) -> Result<Vec<String>> {
    let mut args = intruder_setup(dir, ca, run, n, mission, intruder)?;
    for e in endpoints {
        args.extend(["--connect".to_string(), e.clone()]);
    }
    Ok(args)
}

/// Prints every line of a child's output, as it comes.
fn relay(out: impl std::io::Read + Send + 'static) {
    std::thread::spawn(move || {
        for l in BufReader::new(out)
            .lines()
            .map_while(std::result::Result::ok)
        {
            crate::out!("{l}");
        }
    });
}

/// Checks `launch`'s own options against the run before anything starts
/// (the world checks the rest again).
fn check(opts: &LaunchOptions, resolved: &Resolved) -> Result<()> {
    let n = resolved.fleet.n_vehicles;
    for &i in &opts.skip {
        resolved.check_vehicle("--skip", i)?;
    }
    if (0..n).all(|i| opts.skip.contains(&i)) {
        return Err(Error::Args(format!(
            "`--skip`: every one of the {n} vehicles is skipped"
        )));
    }
    for &(i, n_max) in &opts.misconfigured {
        resolved.check_vehicle("--vehicle-n-max", i)?;
        if n_max == 0 {
            return Err(Error::Args(format!("`--vehicle-n-max {i}:0`: N ≥ 1")));
        }
    }
    let restarts = opts
        .restarts
        .iter()
        .map(|s| parse_restart(s))
        .collect::<Result<Vec<_>>>()?;
    resolved.check_restarts(&restarts)?;
    if let Some(r) = restarts.iter().find(|r| opts.skip.contains(&r.vehicle)) {
        return Err(Error::Args(format!(
            "`--restart {}:…`: vehicle {} is also skipped (--skip)",
            r.vehicle, r.vehicle
        )));
    }
    if opts.clocked && resolved.n_fleets() > 1 {
        return Err(Error::Args(
            "`--clocked`: a clocked mission runs the driving observer only: give one --variant"
                .into(),
        ));
    }
    if opts.clocked && !restarts.is_empty() {
        return Err(Error::Args(
            "`--clocked` with `--restart`: a clocked vehicle restarted by hand joins by itself; planned restarts are lock-step or `--realtime`"
                .into(),
        ));
    }
    Ok(())
}

/// Starts the world, waits for it to listen, starts every vehicle (and the
/// intruder), relays the world's output and waits for all of them. Returns
/// the world's exit code.
///
/// # Errors
/// A process that cannot be started, certificates that cannot be made, or
/// a world that never gets ready.
pub fn launch(opts: &LaunchOptions) -> Result<Exit> {
    let exe = std::env::current_exe()?;
    let resolved = opts.run.resolve()?;
    check(opts, &resolved)?;
    let config = &resolved.fleet;
    let n = config.n_vehicles;
    let fleet = config.fleet_id;
    // This run's authority, certificates, fleet key and mission.
    let dir = PrivateDir::new("coopnav-launch")?;
    let ca = pki::provision(dir.path(), fleet, n, LOCAL_LIFETIME, &local_hosts)?;
    let key_file = dir.path().join("fleet.key");
    secrets::write_key_file(&key_file, &secrets::new_fleet_key()?)?;
    let mission = secrets::new_mission()?.to_hex();
    let creds = CredentialArgs {
        key_file: Some(key_file),
        mission: Some(mission.clone()),
    };
    // The world's endpoint, and one per vehicle: the others connect to it
    // directly.
    let ports = transport::free_ports(n + 1)?;
    let endpoint = transport::loopback_endpoint(ports[0]);
    let vehicle_endpoints: Vec<String> = ports[1..]
        .iter()
        .map(|&p| transport::loopback_endpoint(p))
        .collect();
    let mut world_args = vec!["world".to_string()];
    world_args.extend(opts.run.to_args());
    world_args.extend(TlsFiles::in_dir(dir.path(), fleet, Member::World).to_args());
    world_args.extend(creds.to_args());
    world_args.extend(["--listen".to_string(), endpoint.clone()]);
    let mut push = |k: &str, v: Option<String>| {
        if let Some(v) = v {
            world_args.push(k.to_string());
            world_args.push(v);
        }
    };
    push("--log", opts.log.as_ref().map(|p| p.display().to_string()));
    push(
        "--summary",
        opts.summary.as_ref().map(|p| p.display().to_string()),
    );
    push(
        "--result",
        opts.result.as_ref().map(|p| p.display().to_string()),
    );
    push("--join-timeout", opts.join_timeout_s.map(|v| v.to_string()));
    push("--slot-timeout", opts.slot_timeout_s.map(|v| v.to_string()));
    push("--check-every", opts.check_every.map(|v| v.to_string()));
    if opts.quiet {
        world_args.push("--quiet".into());
    }
    if opts.realtime {
        world_args.push("--realtime".into());
    }
    // The mission start every process is given (UNIX ms).
    let start_at = opts.clocked.then(|| {
        let lead = u64::try_from(CLOCKED_LEAD.as_millis()).unwrap_or(u64::MAX);
        u64::try_from(crate::vehicle::clock::unix_now_us() / 1000).unwrap_or(0) + lead
    });
    if let Some(t) = start_at {
        world_args.extend(["--start-at".to_string(), t.to_string()]);
    }
    for r in &opts.restarts {
        world_args.push("--restart".into());
        world_args.push(r.clone());
    }
    crate::out!(
        "launch: world + {} vehicle processes on {endpoint} (QUIC with mutual TLS, mission {mission})",
        n - opts.skip.iter().filter(|&&i| i < n).count()
    );
    let parent = std::process::id().to_string();
    let mut world = Command::new(&exe)
        .args(&world_args)
        .env(stop::PARENT_ENV, &parent)
        .stdout(Stdio::piped())
        .spawn()?;
    let stdout = world
        .stdout
        .take()
        .ok_or_else(|| Error::Protocol("no stdout of the world".into()))?;
    let lines = line_channel(stdout);
    // The world prints `ready` once it listens and has subscribed.
    let ready_by = Instant::now() + READY_TIMEOUT;
    loop {
        if let Some(s) = stop::requested() {
            signal(&world, s);
            let status = world.wait()?;
            crate::out!("launch: signal {s} before the world was ready (the world: {status})");
            return Ok(Exit::Signal(s));
        }
        match lines.recv_timeout(stop::POLL) {
            Ok(l) if l.trim() == "ready" => break,
            Ok(l) => crate::out!("{l}"),
            Err(mpsc::RecvTimeoutError::Timeout) if Instant::now() < ready_by => {}
            Err(mpsc::RecvTimeoutError::Timeout) => {
                kill(world);
                return Err(Error::Timeout(format!(
                    "launch: {} s elapsed and the world has not printed `ready`",
                    READY_TIMEOUT.as_secs()
                )));
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let status = world.wait()?;
                crate::out!("launch: the world exited before it was ready ({status})");
                return Ok(match Exit::of_code(status.code()) {
                    Exit::Success => Exit::Failure,
                    e => e,
                });
            }
        }
    }
    // The intruder first: it is `ready` once it is linked (and, unless it
    // expects to be blocked, once someone subscribes to what it publishes);
    // it reaches the vehicles as they come up.
    let mut extras = Vec::new();
    if let Some(intruder) = opts.intruder {
        let mut all = vec![endpoint.clone()];
        all.extend(vehicle_endpoints.iter().cloned());
        let started = intruder_args(dir.path(), &ca, &opts.run, n, &mission, intruder, &all)
            .and_then(|args| {
                Ok(Command::new(&exe)
                    .args(&args)
                    .env(stop::PARENT_ENV, &parent)
                    .stdout(Stdio::piped())
                    .spawn()?)
            });
        let mut c = match started {
            Ok(c) => c,
            Err(e) => {
                kill(world);
                return Err(e);
            }
        };
        let ready = c.stdout.take().map(|o| {
            let mut r = BufReader::new(o);
            let mut line = String::new();
            let ok = r.read_line(&mut line).is_ok() && line.trim() == "ready";
            relay(r);
            ok
        });
        extras.push(c);
        if ready != Some(true) {
            for c in extras {
                kill(c);
            }
            kill(world);
            return Err(Error::Protocol("the intruder did not get ready".into()));
        }
    }
    let vehicle = |i: usize, join: bool| {
        let mut args = vec!["vehicle".to_string(), "--id".into(), i.to_string()];
        args.extend(opts.run.to_args());
        if let Some(&(_, n_max)) = opts.misconfigured.iter().find(|(v, _)| *v == i) {
            // The last `--n-max` wins.
            args.extend(["--n-max".to_string(), n_max.to_string()]);
        }
        args.extend(TlsFiles::in_dir(dir.path(), fleet, Member::Vehicle(i)).to_args());
        args.extend(creds.to_args());
        args.extend(["--listen".to_string(), vehicle_endpoints[i].clone()]);
        args.extend(["--connect".to_string(), endpoint.clone()]);
        let state = dir.path().join(format!("vehicle-{i}.state.json"));
        args.extend(["--state-file".to_string(), state.display().to_string()]);
        // One side of each vehicle pair connects (the higher id): links
        // opened from both ends would be deduplicated by closing one, and
        // a closed link is reconnected, so both ends would keep churning.
        // A restarted vehicle connects to the lower ids, the higher ones
        // reconnect to it.
        for e in &vehicle_endpoints[..i] {
            args.extend(["--connect".to_string(), e.clone()]);
        }
        if opts.realtime {
            // A frame later than this misses its slot anyway.
            args.extend(["--frame-timeout".to_string(), "0.25".into()]);
        }
        if join {
            args.push("--join".into());
        }
        if let Some(t) = start_at {
            args.extend(["--start-at".to_string(), t.to_string()]);
        }
        Command::new(&exe)
            .args(&args)
            .env(stop::PARENT_ENV, &parent)
            .stdout(Stdio::null())
            .spawn()
    };
    // (vehicle, process, killed by `@kill`), in start order.
    let mut children: Vec<(usize, Child, bool)> = Vec::new();
    for i in (0..n).filter(|i| !opts.skip.contains(i)) {
        match vehicle(i, false) {
            Ok(c) => children.push((i, c, false)),
            Err(e) => {
                for c in children.into_iter().map(|(_, c, _)| c).chain(extras) {
                    kill(c);
                }
                kill(world);
                return Err(e.into());
            }
        }
    }
    // Relay the world's lines and act on its `@kill` and `@start`, until
    // it exits; a signal is forwarded to the world (which ends the run and
    // tells the vehicles) and to the intruder.
    let mut stopping: Option<(i32, Instant)> = None;
    loop {
        if stopping.is_none()
            && let Some(s) = stop::requested()
        {
            crate::out!("launch: signal {s}: stopping the world, which ends the run");
            signal(&world, s);
            for c in &extras {
                signal(c, s);
            }
            stopping = Some((s, Instant::now()));
        }
        if let Some((s, since)) = stopping
            && since.elapsed() > WORLD_STOP_TIMEOUT
        {
            crate::out!(
                "launch: the world has not ended {} s after signal {s}: killing it",
                WORLD_STOP_TIMEOUT.as_secs()
            );
            // SIGKILL; an exited world is fine.
            let _ = world.kill();
        }
        let l = match lines.recv_timeout(stop::POLL) {
            Ok(l) => l,
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        };
        let control = |p: &str| {
            l.strip_prefix(p)
                .and_then(|v| v.trim().parse::<usize>().ok())
        };
        if let Some(v) = control("@kill ") {
            for (_, c, killed) in children.iter_mut().filter(|(i, _, _)| *i == v) {
                // `Child::kill` is SIGKILL on Unix; an exited child is fine.
                let _ = c.kill();
                let _ = c.wait();
                *killed = true;
            }
            crate::out!("launch: vehicle {v} killed (SIGKILL)");
        } else if let Some(v) = control("@start ") {
            if stopping.is_some() {
                continue;
            }
            match vehicle(v, true) {
                Ok(c) => {
                    crate::out!("launch: vehicle {v} restarted (pid {})", c.id());
                    children.push((v, c, false));
                }
                Err(e) => crate::out!("launch: vehicle {v} could not be restarted: {e}"),
            }
        } else {
            crate::out!("{l}");
        }
    }
    let status = world.wait()?;
    for c in extras {
        kill(c);
    }
    reap(children);
    drop(dir);
    Ok(match stopping {
        Some((s, _)) => Exit::Signal(s),
        None => Exit::of_code(status.code()),
    })
}

/// How long `launch` waits for the world's `ready`.
pub const READY_TIMEOUT: Duration = Duration::from_secs(60);
/// How long `launch` waits for the world to end after forwarding a signal.
pub const WORLD_STOP_TIMEOUT: Duration = Duration::from_secs(30);
/// How long the vehicles have to exit once the world has ended, before
/// `launch` sends them SIGTERM, and as long again before SIGKILL.
pub const VEHICLE_EXIT_TIMEOUT: Duration = Duration::from_secs(5);

/// The world's lines, as a thread reads them (the channel closes when the
/// world's standard output does).
fn line_channel(out: impl std::io::Read + Send + 'static) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for l in BufReader::new(out)
            .lines()
            .map_while(std::result::Result::ok)
        {
            if tx.send(l).is_err() {
                break;
            }
        }
    });
    rx
}

/// Sends signal `s` (SIGINT or SIGTERM) to `c`; a child that has exited
/// already is fine.
fn signal(c: &Child, s: i32) {
    use rustix::process::{Pid, Signal, kill_process};
    let sig = if s == signal_hook::consts::SIGINT {
        Signal::INT
    } else {
        Signal::TERM
    };
    let _ = kill_process(Pid::from_child(c), sig);
}

/// Waits for the vehicles to exit after the world ended the run: SIGTERM
/// after [`VEHICLE_EXIT_TIMEOUT`], SIGKILL after as long again. Reports a
/// vehicle that failed (but not one `@kill` killed).
fn reap(children: Vec<(usize, Child, bool)>) {
    let started = Instant::now();
    let mut termed = false;
    let mut left = children;
    while !left.is_empty() {
        let mut still = Vec::new();
        for (i, mut c, killed) in left {
            match c.try_wait() {
                Ok(Some(s)) => {
                    if !s.success() && !killed {
                        crate::out!("launch: vehicle {i} exited with {s}");
                    }
                }
                Ok(None) => still.push((i, c, killed)),
                Err(_) => kill(c),
            }
        }
        left = still;
        if left.is_empty() {
            break;
        }
        let waited = started.elapsed();
        if waited > 2 * VEHICLE_EXIT_TIMEOUT {
            for (i, c, _) in left {
                crate::out!("launch: vehicle {i} did not exit after SIGTERM: SIGKILL");
                kill(c);
            }
            break;
        }
        if waited > VEHICLE_EXIT_TIMEOUT && !termed {
            termed = true;
            for (i, c, _) in &left {
                crate::out!(
                    "launch: vehicle {i} still runs {} s after the world ended: SIGTERM",
                    VEHICLE_EXIT_TIMEOUT.as_secs()
                );
                signal(c, signal_hook::consts::SIGTERM);
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}
