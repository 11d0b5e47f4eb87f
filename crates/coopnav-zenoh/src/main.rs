//! `coopnav-zenoh`: the fleet over Zenoh, one process per vehicle.
//!
//! ```text
//! coopnav-zenoh launch    [run options] [--skip I]... [--log F] [--summary F] [--result F]
//! coopnav-zenoh world     [run options] [security] --listen quic/HOST:PORT [--log F] …
//! coopnav-zenoh vehicle   --id I [run options] [security] --listen quic/HOST:PORT --connect EP...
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
use std::time::Duration;

use coopnav_sim::Restart;
use coopnav_zenoh::launch::{LaunchOptions, launch};
use coopnav_zenoh::pki::Member;
use coopnav_zenoh::{Args, VehicleOptions, World, WorldOptions, run_vehicle, secrets, tools};

type BoxError = Box<dyn std::error::Error + Send + Sync>;

const USAGE: &str =
    "usage: coopnav-zenoh <launch|world|vehicle|intrude|provision|mission> [options]
  launch    [run options] [--skip I]... [--log FILE] [--summary FILE] [--result FILE] [--quiet]
            [--join-timeout S] [--slot-timeout S] [--check-every K]
            [--intruder wrong-key|forged-end|other-fleet:F] [--vehicle-n-max I:N]...
            [--realtime] [--restart I:DOWN:UP]...  (SIGKILL at DOWN, restart with --join at UP)
            (makes a certificate authority, the certificates, a fleet key and a mission id)
  world     [run options] [security] --listen quic/HOST:PORT [--log FILE] [--summary FILE]
            [--result FILE] [--join-timeout S] [--slot-timeout S] [--check-every K] [--quiet]
            [--realtime] [--restart I:DOWN:UP]...
  vehicle   --id I [run options] [security] [--listen quic/HOST:PORT] --connect EP [--connect EP]...
            [--idle-timeout S] [--frame-timeout S] [--join]
            (connect to the world and to the listen endpoints of the lower ids)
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
             --mission HEX (32 hex digits, the same for every process of a mission)";

fn seconds(a: &mut Args, name: &str, default: f64) -> Result<Duration, BoxError> {
    let s: f64 = a.get(name)?.unwrap_or(default);
    Duration::try_from_secs_f64(s).map_err(|e| format!("`{name} {s}`: {e}").into())
}

/// `I:DOWN:UP`: vehicle I is killed at slot DOWN and restarted at slot UP,
/// with a 1 m own prior and the operating area `(0, 0) ± 100 m`.
fn parse_restart(s: &str) -> Result<Restart, BoxError> {
    let p: Vec<&str> = s.split(':').collect();
    let [v, down, up] = p.as_slice() else {
        return Err(format!("--restart `{s}`: expected I:DOWN:UP").into());
    };
    let (down, up): (u64, u64) = (down.parse()?, up.parse()?);
    let vehicle: usize = v.parse()?;
    if down < 2 || up <= down {
        return Err(format!("--restart `{s}`: needs 2 ≤ DOWN < UP").into());
    }
    Ok(Restart {
        vehicle,
        down_from: down,
        up_at: Some(up),
        own_radius: 1.0,
        area: ([0.0, 0.0], 100.0),
    })
}

fn world(mut a: Args) -> Result<(), BoxError> {
    let run = a.run_options()?;
    let listen = a.all("--listen");
    if listen.is_empty() {
        return Err("world needs --listen quic/127.0.0.1:PORT".into());
    }
    let security = a.security(run.fleet_id, Member::World)?;
    let opts = WorldOptions {
        run,
        listen,
        security,
        join_timeout: seconds(&mut a, "--join-timeout", 30.0)?,
        slot_timeout: seconds(&mut a, "--slot-timeout", 60.0)?,
        realtime: a.flag("--realtime"),
        check_every: a.get("--check-every")?.unwrap_or(1),
        log: a.get::<PathBuf>("--log")?,
        summary: a.get::<PathBuf>("--summary")?,
        result: a.get::<PathBuf>("--result")?,
        quiet: a.flag("--quiet"),
        restarts: a
            .all("--restart")
            .iter()
            .map(|s| parse_restart(s))
            .collect::<Result<_, _>>()?,
    };
    a.finish()?;
    let w = World::new(opts)?;
    // `launch` starts the vehicles on this line.
    println!("ready");
    w.run()?;
    Ok(())
}

fn vehicle(mut a: Args) -> Result<(), BoxError> {
    let id: usize = a.get("--id")?.ok_or("vehicle needs --id I")?;
    let run = a.run_options()?;
    let connect = a.all("--connect");
    if connect.is_empty() {
        return Err("vehicle needs --connect quic/HOST:PORT".into());
    }
    let security = a.security(run.fleet_id, Member::Vehicle(id))?;
    let opts = VehicleOptions {
        listen: a.all("--listen"),
        connect,
        idle_timeout: seconds(&mut a, "--idle-timeout", 120.0)?,
        frame_timeout: seconds(&mut a, "--frame-timeout", 10.0)?,
        launch: None,
        tls: security.tls,
        credentials: security.credentials,
    };
    let join = a.flag("--join");
    a.finish()?;
    // The vehicle's own configuration files: its fleet configuration and
    // the launch plan (everyone at the reference velocity over slot 0 → 1).
    let resolved = run.resolve()?;
    let (setup, _) = resolved.world()?;
    let opts = VehicleOptions {
        launch: setup.launch,
        ..opts
    };
    // One node per observer: the driving one, then the shadows.
    let configs = (0..resolved.n_fleets())
        .map(|f| resolved.fleet_config(f))
        .collect();
    let slots = run_vehicle(id, configs, opts, join)?;
    eprintln!("vehicle {id}: {slots} slots, done");
    Ok(())
}

fn do_launch(mut a: Args) -> Result<ExitCode, BoxError> {
    let run = a.run_options()?;
    let skip = a
        .all("--skip")
        .iter()
        .map(|s| s.parse::<usize>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("--skip: {e}"))?;
    let opts = LaunchOptions {
        run,
        skip,
        log: a.get("--log")?,
        summary: a.get("--summary")?,
        result: a.get("--result")?,
        join_timeout_s: a.get("--join-timeout")?,
        slot_timeout_s: a.get("--slot-timeout")?,
        check_every: a.get("--check-every")?,
        intruder: a.get("--intruder")?,
        misconfigured: a
            .all("--vehicle-n-max")
            .iter()
            .map(|s| {
                let (v, n) = s.split_once(':').ok_or("--vehicle-n-max I:N")?;
                Ok((v.parse()?, n.parse()?))
            })
            .collect::<Result<_, BoxError>>()?,
        quiet: a.flag("--quiet"),
        realtime: a.flag("--realtime"),
        restarts: a.all("--restart"),
    };
    a.finish()?;
    let code = launch(&opts)?;
    Ok(if code == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Prints a fresh mission id (not a secret).
fn mission(a: &Args) -> Result<ExitCode, BoxError> {
    a.finish()?;
    println!("{}", secrets::new_mission()?.to_hex());
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    // Zenoh's own log (links, TLS handshakes, access-control denials) when
    // RUST_LOG asks for it, e.g. `RUST_LOG=zenoh=info`.
    zenoh::try_init_log_from_env();
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let Some((cmd, rest)) = argv.split_first() else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    let args = match Args::parse(rest) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let result = match cmd.as_str() {
        "launch" => do_launch(args),
        "world" => world(args).map(|()| ExitCode::SUCCESS),
        "vehicle" => vehicle(args).map(|()| ExitCode::SUCCESS),
        "intrude" => tools::intrude(args)
            .map(|()| ExitCode::SUCCESS)
            .map_err(BoxError::from),
        "provision" => tools::provision(args)
            .map(|()| ExitCode::SUCCESS)
            .map_err(BoxError::from),
        "mission" => mission(&args),
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            Ok(ExitCode::SUCCESS)
        }
        other => Err(format!("unknown command `{other}`\n{USAGE}").into()),
    };
    match result {
        Ok(c) => c,
        Err(e) => {
            eprintln!("coopnav-zenoh {cmd}: {e}");
            ExitCode::FAILURE
        }
    }
}
