//! `coopnav-zenoh`: the fleet over Zenoh, one process per vehicle.
//!
//! ```text
//! coopnav-zenoh launch    [run options] [--skip I]... [--log F] [--summary F] [--result F]
//! coopnav-zenoh world     [run options] [security] --listen quic/HOST:PORT [--log F] …
//! coopnav-zenoh vehicle   --id I [run options] [security] --listen quic/HOST:PORT --connect EP...
//!                         [--state-file PATH|none]
//! coopnav-zenoh intrude   [run options of the intruder] [security] --target-fleet F --connect EP
//! coopnav-zenoh provision --dir DIR --fleet-id F --vehicles N [--host MEMBER=HOST]...
//! coopnav-zenoh mission
//! run options: --config auv|drone|FILE --variant ccg|cz|noncoop[,…]... --seed S --steps K
//!              --loss P --loss-tolerant --n-max N --fleet-id F
//! security:    --tls-ca FILE --tls-cert FILE --tls-key FILE --key-file FILE --mission HEX
//!              (or the fleet key in COOPNAV_FLEET_KEY instead of --key-file)
//! (the observers: the file's `variants` or `--variant`'s, the first driving,
//! the others shadow fleets)
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use coopnav_zenoh::exit::Exit;
use coopnav_zenoh::launch::{LaunchOptions, launch};
use coopnav_zenoh::options::parse_restart;
use coopnav_zenoh::pki::{Member, TlsIdentity, common_name};
use coopnav_zenoh::vehicle::{ClockOptions, StateFile, VehicleState};
use coopnav_zenoh::{
    Args, Error, Result, VehicleOptions, World, WorldOptions, out, run_vehicle, secrets, tools,
};

const USAGE: &str =
    "usage: coopnav-zenoh <launch|world|vehicle|intrude|provision|mission> [options]
  launch    [run options] [--skip I]... [--log FILE] [--summary FILE] [--result FILE] [--quiet]
            [--join-timeout S] [--slot-timeout S] [--check-every K]
            [--intruder wrong-key|forged-end|other-fleet:F] [--vehicle-n-max I:N]...
            [--realtime] [--restart I:DOWN:UP]...  (SIGKILL at DOWN, restart with --join at UP)
            [--clocked]  (every vehicle on its own clock from a start 4 s ahead: --start-at)
            (makes a certificate authority, the certificates, a fleet key and a mission id)
  world     [run options] [security] --listen quic/HOST:PORT [--log FILE] [--summary FILE]
            [--result FILE] [--join-timeout S] [--slot-timeout S] [--check-every K] [--quiet]
            [--realtime] [--restart I:DOWN:UP]...
            [--start-at MS]  (real time from this UNIX time in ms, as one participant:
            it publishes the sensor readings and applies the commands)
  vehicle   --id I [run options] [security] [--listen quic/HOST:PORT] --connect EP [--connect EP]...
            [--idle-timeout S] [--frame-timeout S] [--state-file PATH|none]
            [--start-at MS [--clock-tolerance S]]  (slots by its own clock from this UNIX
            time in ms; readings on coopnav/F/sensor/I, inputs on coopnav/F/command/I)
            (connect to the world and to the listen endpoints of the lower ids;
            started late or again after a crash, it joins the running fleet by
            itself; --mission and --key-file default to the state file's)
  intrude   [run options of the intruder] [security] --target-fleet F --connect EP...
            [--mode frames|end] [--as-vehicle I] [--blocked] [--duration S]
  provision --dir DIR --fleet-id F --vehicles N [--host world=HOST] [--host I=HOST]... [--days D]
            (a new directory: ca.pem, ca.key, a certificate and key per member, fleet.key)
  mission   (prints a fresh random mission id)
run options: --config auv|drone|FILE --variant ccg|cz|noncoop[,...]... --seed S --steps K
             --loss P --loss-tolerant --n-max N --fleet-id F
             (FILE: a scenarios TOML file; auv and drone are its built-in ones;
             observers: the file's variants or --variant's, the first driving,
             the others shadow fleets on the same trajectory)
security:    --tls-ca FILE --tls-cert FILE --tls-key FILE (mutual TLS on every link)
             --key-file FILE (the fleet key, 64 hex digits, mode 0600; or COOPNAV_FLEET_KEY)
             --mission HEX (32 hex digits, the same for every process of a mission)
exit status: 0 ok, 1 failure, 2 invalid option, 3 containment failed, 4 vehicle lost,
             5 timeout, 6 refused, 128+s stopped by signal s (docs/deployment.md)";

fn world(mut a: Args) -> Result<Exit> {
    let run = a.run_options()?;
    let listen = a.all("--listen");
    if listen.is_empty() {
        return Err(Error::Args(
            "world needs --listen quic/127.0.0.1:PORT".into(),
        ));
    }
    let restarts = a
        .all("--restart")
        .iter()
        .map(|s| parse_restart(s))
        .collect::<Result<Vec<_>>>()?;
    let opts = WorldOptions {
        join_timeout: a.seconds("--join-timeout", 30.0)?,
        slot_timeout: a.seconds("--slot-timeout", 60.0)?,
        realtime: a.flag("--realtime"),
        start_at_ms: a.get("--start-at")?,
        check_every: a.get("--check-every")?.unwrap_or(1),
        log: a.get::<PathBuf>("--log")?,
        summary: a.get::<PathBuf>("--summary")?,
        result: a.get::<PathBuf>("--result")?,
        quiet: a.flag("--quiet"),
        security: a.security(run.fleet_id, Member::World)?,
        restarts,
        listen,
        run,
    };
    a.finish()?;
    let w = World::new(opts)?;
    // `launch` starts the vehicles on this line.
    out::line("ready");
    let (summary, result) = w.run()?;
    Ok(coopnav_zenoh::world::exit_status(&summary, &result))
}

/// The state file of vehicle `id` of fleet `fleet`: `--state-file PATH`,
/// `none` for none, by default `$XDG_STATE_HOME/coopnav/` (else
/// `$HOME/.local/state/coopnav/`) `fleet-F-vehicle-I.json`.
fn state_path(a: &mut Args, fleet: u64, id: usize) -> Result<Option<PathBuf>> {
    match a.get::<String>("--state-file")? {
        Some(p) if p == "none" => Ok(None),
        Some(p) => Ok(Some(PathBuf::from(p))),
        None => {
            let base = std::env::var_os("XDG_STATE_HOME")
                .map(PathBuf::from)
                .or_else(|| {
                    std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/state"))
                });
            Ok(base.map(|b| {
                b.join("coopnav")
                    .join(format!("fleet-{fleet}-vehicle-{id}.json"))
            }))
        }
    }
}

fn vehicle(mut a: Args) -> Result<Exit> {
    let id: usize = a
        .get("--id")?
        .ok_or_else(|| Error::Args("vehicle needs --id I".into()))?;
    let run = a.run_options()?;
    let connect = a.all("--connect");
    if connect.is_empty() {
        return Err(Error::Args("vehicle needs --connect quic/HOST:PORT".into()));
    }
    // Checked before anything else: a bad id or configuration fails at once.
    let resolved = run.resolve()?;
    resolved.check_vehicle("--id", id)?;
    let files = a.tls_files()?.ok_or_else(|| {
        Error::Args("every link is TLS: give --tls-ca FILE --tls-cert FILE --tls-key FILE".into())
    })?;
    let tls = TlsIdentity::load(&files, &common_name(run.fleet_id, Member::Vehicle(id)))?;
    // The mission and the key file: the command line's, else the state
    // file's (a restart by hand needs neither again).
    let state_path = state_path(&mut a, run.fleet_id, id)?;
    let saved = match &state_path {
        Some(p) => VehicleState::load(p)?,
        None => None,
    };
    let mut creds = a.credential_args()?;
    if let Some(s) = saved
        .as_ref()
        .filter(|s| s.vehicle == id && s.fleet_id == run.fleet_id)
    {
        if creds.mission.is_none() {
            creds.mission = Some(s.mission.clone());
        }
        if creds.key_file.is_none() {
            creds.key_file.clone_from(&s.key_file);
        }
    }
    let credentials = creds.load()?;
    let state = match (state_path, &creds.mission) {
        (Some(path), Some(mission)) => Some(StateFile {
            path,
            mission: mission.clone(),
            key_file: creds
                .key_file
                .as_ref()
                .map(|k| std::fs::canonicalize(k).unwrap_or_else(|_| k.clone())),
        }),
        _ => None,
    };
    let clock = match a.get::<u64>("--start-at")? {
        Some(start_at_ms) => Some(ClockOptions {
            start_at_ms,
            tolerance_us: i64::try_from(a.seconds("--clock-tolerance", 0.05)?.as_micros())
                .unwrap_or(i64::MAX),
            steps: resolved.steps(),
        }),
        None => None,
    };
    let opts = VehicleOptions {
        listen: a.all("--listen"),
        connect,
        idle_timeout: a.seconds("--idle-timeout", 120.0)?,
        frame_timeout: a.seconds("--frame-timeout", 10.0)?,
        launch: None,
        tls,
        credentials,
        state,
        clock,
    };
    // Kept for old scripts: a vehicle joins a running fleet by itself.
    let join = a.flag("--join");
    a.finish()?;
    if join && !resolved.loss_tolerant() {
        return Err(Error::Args(
            "`--join`: joining a running fleet needs the loss-tolerant mode \
             (--loss-tolerant, --loss P > 0, or link.mode = \"tolerant\")"
                .into(),
        ));
    }
    // The vehicle's own configuration files: its fleet configuration and
    // the launch plan (everyone at the reference velocity over slot 0 → 1).
    let (setup, _) = resolved.world()?;
    let opts = VehicleOptions {
        launch: setup.launch,
        ..opts
    };
    // One node per observer: the driving one, then the shadows.
    let configs = (0..resolved.n_fleets())
        .map(|f| resolved.fleet_config(f))
        .collect();
    let slots = run_vehicle(id, configs, opts)?;
    coopnav_zenoh::err!("vehicle {id}: {slots} slots, done");
    Ok(Exit::Success)
}

fn do_launch(mut a: Args) -> Result<Exit> {
    let run = a.run_options()?;
    let skip = a
        .all("--skip")
        .iter()
        .map(|s| {
            s.parse::<usize>()
                .map_err(|e| Error::Args(format!("`--skip {s}`: {e}")))
        })
        .collect::<Result<Vec<_>>>()?;
    let misconfigured = a
        .all("--vehicle-n-max")
        .iter()
        .map(|s| {
            let bad = |e: &dyn std::fmt::Display| {
                Error::Args(format!("`--vehicle-n-max {s}`: {e} (expected I:N)"))
            };
            let (v, n) = s.split_once(':').ok_or_else(|| bad(&"no `:`"))?;
            Ok((
                v.parse().map_err(|e| bad(&e))?,
                n.parse().map_err(|e| bad(&e))?,
            ))
        })
        .collect::<Result<_>>()?;
    let positive = |a: &mut Args, name: &str| -> Result<Option<f64>> {
        match a.get::<f64>(name)? {
            Some(s) if !(s.is_finite() && s > 0.0) => Err(Error::Args(format!(
                "`{name} {s}`: needs a positive number of seconds"
            ))),
            v => Ok(v),
        }
    };
    let opts = LaunchOptions {
        skip,
        log: a.get("--log")?,
        summary: a.get("--summary")?,
        result: a.get("--result")?,
        join_timeout_s: positive(&mut a, "--join-timeout")?,
        slot_timeout_s: positive(&mut a, "--slot-timeout")?,
        check_every: a.get("--check-every")?,
        intruder: a.get("--intruder")?,
        misconfigured,
        quiet: a.flag("--quiet"),
        realtime: a.flag("--realtime"),
        clocked: a.flag("--clocked"),
        restarts: a.all("--restart"),
        run,
    };
    a.finish()?;
    launch(&opts)
}

/// Prints a fresh mission id (not a secret).
fn mission(a: &Args) -> Result<Exit> {
    a.finish()?;
    out::line(&secrets::new_mission()?.to_hex());
    Ok(Exit::Success)
}

fn main() -> ExitCode {
    // Zenoh's own log (links, TLS handshakes, access-control denials) when
    // RUST_LOG asks for it, e.g. `RUST_LOG=zenoh=info`.
    zenoh::try_init_log_from_env();
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let Some((cmd, rest)) = argv.split_first() else {
        out::err_line(USAGE);
        return Exit::Invalid.into();
    };
    let args = match Args::parse(rest) {
        Ok(a) => a,
        Err(e) => {
            out::err_line(&format!("coopnav-zenoh {cmd}: {e}\n{USAGE}"));
            return Exit::Invalid.into();
        }
    };
    // SIGINT and SIGTERM end the long-running roles cleanly (`stop`); the
    // test intruder keeps their default action (it ends at once).
    if matches!(cmd.as_str(), "launch" | "world" | "vehicle")
        && let Err(e) = coopnav_zenoh::stop::install()
    {
        out::err_line(&format!("coopnav-zenoh {cmd}: {e}"));
        return Exit::of_error(&e).into();
    }
    let result = match cmd.as_str() {
        "launch" => do_launch(args),
        "world" => world(args),
        "vehicle" => vehicle(args),
        "intrude" => tools::intrude(args).map(|()| Exit::Success),
        "provision" => tools::provision(args).map(|()| Exit::Success),
        "mission" => mission(&args),
        "help" | "--help" | "-h" => {
            out::line(USAGE);
            Ok(Exit::Success)
        }
        other => Err(Error::Args(format!("unknown command `{other}`\n{USAGE}"))),
    };
    let exit = match result {
        Ok(exit) => exit,
        Err(e) => {
            out::err_line(&format!("coopnav-zenoh {cmd}: {e}"));
            Exit::of_error(&e)
        }
    };
    if exit != Exit::Success {
        out::err_line(&format!(
            "coopnav-zenoh {cmd}: exit status {} ({exit:?}; docs/deployment.md, \"Exit status\")",
            exit.code()
        ));
    }
    exit.into()
}
