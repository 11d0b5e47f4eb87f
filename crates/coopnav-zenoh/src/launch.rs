//! `launch`: the world and one process per vehicle, on 127.0.0.1.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::options::RunOptions;
use crate::transport;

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
    /// Also start an intruder ([`intruder_args`]): a process that publishes
    /// genuine frames of the fleet with this id on this fleet's frame keys.
    pub intruder: Option<u64>,
    /// No per-slot progress lines from the world.
    pub quiet: bool,
    /// Real-time slots instead of lock-step.
    pub realtime: bool,
    /// Passed to the world (`--restart I:DOWN:UP`): `launch` kills vehicle
    /// `I` with SIGKILL when the world says `@kill I` and starts it again
    /// with `--join` when it says `@start I`.
    pub restarts: Vec<String>,
}

fn kill(mut c: Child) {
    // The child may have exited already: both calls then fail harmlessly.
    let _ = c.kill();
    let _ = c.wait();
}

/// The command line of an intruder: `intrude` with the run options of fleet
/// `other`, targeting the fleet of `run`, connected to `endpoints` (the world
/// and every vehicle: Zenoh peers do not forward for each other, so a rogue
/// node reaches the vehicles it has a link to).
pub fn intruder_args(run: &RunOptions, other: u64, endpoints: &[String]) -> Vec<String> {
    let mut args = vec!["intrude".to_string()];
    let foreign = RunOptions {
        fleet_id: other,
        ..run.clone()
    };
    args.extend(foreign.to_args());
    args.extend([
        "--target-fleet".to_string(),
        run.fleet_id.to_string(),
        "--duration".into(),
        "3600".into(),
    ]);
    for e in endpoints {
        args.extend(["--connect".to_string(), e.clone()]);
    }
    args
}

/// Starts the world, waits for it to listen, starts every vehicle (and the
/// extra processes), relays the world's output and waits for all of them.
/// Returns the world's exit code.
///
/// # Errors
/// A process that cannot be started, or a world that never gets ready.
pub fn launch(opts: &LaunchOptions) -> Result<i32> {
    let exe = std::env::current_exe()?;
    let config = opts.run.config()?;
    let n = config.n_vehicles;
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
    for r in &opts.restarts {
        world_args.push("--restart".into());
        world_args.push(r.clone());
    }
    println!(
        "launch: world + {} vehicle processes on {endpoint}",
        n - opts.skip.iter().filter(|&&i| i < n).count()
    );
    let mut world = Command::new(&exe)
        .args(&world_args)
        .stdout(Stdio::piped())
        .spawn()?;
    let stdout = world
        .stdout
        .take()
        .ok_or_else(|| Error::Protocol("no stdout of the world".into()))?;
    let mut lines = BufReader::new(stdout).lines();
    // The world prints `ready` once it listens and has subscribed.
    let ready_by = Instant::now() + Duration::from_secs(60);
    loop {
        match lines.next() {
            Some(Ok(l)) if l.trim() == "ready" => break,
            Some(Ok(l)) => println!("{l}"),
            _ => {
                kill(world);
                return Err(Error::Protocol(
                    "the world exited before it was ready".into(),
                ));
            }
        }
        if Instant::now() > ready_by {
            kill(world);
            return Err(Error::Timeout("the world did not get ready".into()));
        }
    }
    // The intruder first: it is `ready` once the world subscribes to its
    // frames; it reaches the vehicles as they come up.
    let mut extras = Vec::new();
    let mut extra_out = Vec::new();
    if let Some(other) = opts.intruder {
        let mut all = vec![endpoint.clone()];
        all.extend(vehicle_endpoints.iter().cloned());
        let args = intruder_args(&opts.run, other, &all);
        let mut c = match Command::new(&exe)
            .args(&args)
            .stdout(Stdio::piped())
            .spawn()
        {
            Ok(c) => c,
            Err(e) => {
                kill(world);
                return Err(e.into());
            }
        };
        let ready = c.stdout.take().map(|o| {
            let mut r = BufReader::new(o);
            let mut line = String::new();
            let ok = r.read_line(&mut line).is_ok() && line.trim() == "ready";
            extra_out.push(r);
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
        args.extend(["--listen".to_string(), vehicle_endpoints[i].clone()]);
        args.extend(["--connect".to_string(), endpoint.clone()]);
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
        Command::new(&exe).args(&args).stdout(Stdio::null()).spawn()
    };
    // (vehicle, process), in start order.
    let mut children: Vec<(usize, Child)> = Vec::new();
    for i in (0..n).filter(|i| !opts.skip.contains(i)) {
        match vehicle(i, false) {
            Ok(c) => children.push((i, c)),
            Err(e) => {
                for c in children.into_iter().map(|(_, c)| c).chain(extras) {
                    kill(c);
                }
                kill(world);
                return Err(e.into());
            }
        }
    }
    for l in lines.map_while(std::result::Result::ok) {
        let control = |p: &str| {
            l.strip_prefix(p)
                .and_then(|v| v.trim().parse::<usize>().ok())
        };
        if let Some(v) = control("@kill ") {
            for (_, c) in children.iter_mut().filter(|(i, _)| *i == v) {
                // `Child::kill` is SIGKILL on Unix; an exited child is fine.
                let _ = c.kill();
                let _ = c.wait();
            }
            println!("launch: vehicle {v} killed (SIGKILL)");
        } else if let Some(v) = control("@start ") {
            match vehicle(v, true) {
                Ok(c) => {
                    println!("launch: vehicle {v} restarted (pid {})", c.id());
                    children.push((v, c));
                }
                Err(e) => println!("launch: vehicle {v} could not be restarted: {e}"),
            }
        } else {
            println!("{l}");
        }
    }
    let status = world.wait()?;
    for c in extras {
        kill(c);
    }
    drop(extra_out);
    // Vehicles exit when the world ends the run; give them a moment.
    let deadline = Instant::now() + Duration::from_secs(5);
    for (_, mut c) in children {
        loop {
            match c.try_wait() {
                Ok(Some(_)) => break,
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(50));
                }
                _ => {
                    kill(c);
                    break;
                }
            }
        }
    }
    Ok(status.code().unwrap_or(1))
}
