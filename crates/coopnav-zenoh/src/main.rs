//! `coopnav-zenoh`: the fleet over Zenoh, one process per vehicle.
//!
//! ```text
//! coopnav-zenoh launch  [run options] [--skip I]... [--log F] [--summary F] [--result F]
//! coopnav-zenoh world   [run options] --listen tcp/HOST:PORT [--log F] [--summary F] [--result F]
//! coopnav-zenoh vehicle --id I [run options] --listen tcp/HOST:PORT --connect EP...
//! coopnav-zenoh intrude [run options of the intruder] --target-fleet F --connect EP
//! run options: --config auv|drone|FILE --variant ccg|cz|noncoop[,…]... --seed S --steps K
//!              --loss P --loss-tolerant --n-max N --fleet-id F
//! (the observers: the file's `variants` or `--variant`'s, the first driving,
//! the others shadow fleets)
//! ```

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use coopnav::sim::Restart;
use coopnav_zenoh::launch::{LaunchOptions, launch};
use coopnav_zenoh::{Args, VehicleOptions, World, WorldOptions, keys, run_vehicle, transport};
use zenoh::Wait;

type BoxError = Box<dyn std::error::Error + Send + Sync>;

const USAGE: &str = "usage: coopnav-zenoh <launch|world|vehicle|intrude> [options]
  launch   [run options] [--skip I]... [--log FILE] [--summary FILE] [--result FILE] [--quiet]
           [--join-timeout S] [--slot-timeout S] [--check-every K] [--intruder FLEET_ID]
           [--realtime] [--restart I:DOWN:UP]...  (SIGKILL at DOWN, restart with --join at UP)
  world    [run options] --listen tcp/HOST:PORT [--log FILE] [--summary FILE] [--result FILE]
           [--join-timeout S] [--slot-timeout S] [--check-every K] [--quiet] [--realtime]
           [--restart I:DOWN:UP]...
  vehicle  --id I [run options] [--listen tcp/HOST:PORT] --connect EP [--connect EP]...
           [--idle-timeout S] [--frame-timeout S] [--join]
           (connect to the world and to the listen endpoints of the lower ids)
  intrude  [run options of the intruder] --target-fleet F --connect EP [--duration S]
run options: --config auv|drone|FILE --variant ccg|cz|noncoop[,...]... --seed S --steps K
             --loss P --loss-tolerant --n-max N --fleet-id F
             (FILE: a scenarios TOML file; auv and drone are its built-in ones;
             observers: the file's variants or --variant's, the first driving,
             the others shadow fleets on the same trajectory)";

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
        return Err("world needs --listen tcp/127.0.0.1:PORT".into());
    }
    let opts = WorldOptions {
        run,
        listen,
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
        return Err("vehicle needs --connect tcp/HOST:PORT".into());
    }
    let opts = VehicleOptions {
        listen: a.all("--listen"),
        connect,
        idle_timeout: seconds(&mut a, "--idle-timeout", 120.0)?,
        frame_timeout: seconds(&mut a, "--frame-timeout", 10.0)?,
        launch: None,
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

/// Publishes a genuine frame of another fleet (the run options' fleet id) on
/// the target fleet's frame key of vehicle 0: once as soon as someone
/// subscribes (then prints `ready`), then every 50 ms, to every peer it is
/// connected to.
fn intrude(mut a: Args) -> Result<(), BoxError> {
    let run = a.run_options()?;
    let target: u64 = a
        .get("--target-fleet")?
        .ok_or("intrude needs --target-fleet F")?;
    let connect = a.all("--connect");
    let duration = seconds(&mut a, "--duration", 30.0)?;
    a.finish()?;
    let mut node = coopnav::Node::new(0, run.config()?)?;
    let out = node.step(coopnav::SlotInput {
        k: 1,
        ..coopnav::SlotInput::default()
    })?;
    let frame = out
        .broadcast
        .ok_or("the intruder's node did not broadcast")?;
    let session = transport::open(&[], &connect)?;
    let key = keys::frame(target, 0);
    let publisher = session
        .declare_publisher(key)
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .wait()?;
    // Wait until the target fleet's world subscribes, so that the first
    // frame is surely received (`launch` starts the vehicles after `ready`).
    let end = Instant::now() + duration;
    while !publisher.matching_status().wait()?.matching() {
        if Instant::now() > end {
            return Err("nobody subscribes to the target fleet's frames".into());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    publisher.put(frame.clone()).wait()?;
    println!("ready");
    while Instant::now() < end {
        std::thread::sleep(Duration::from_millis(50));
        publisher.put(frame.clone()).wait()?;
    }
    Ok(())
}

fn main() -> ExitCode {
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
        "intrude" => intrude(args).map(|()| ExitCode::SUCCESS),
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
