//! The commands beside the fleet's own processes: `provision` (a fleet's
//! certificates and key for real machines) and `intrude` (an attacker, for
//! the tests).

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use zenoh::Wait;

use crate::control::{self, Sealer, Stream};
use crate::error::{Error, Result};
use crate::options::Args;
use crate::pki::{self, Member, TlsIdentity};
use crate::wire::ToVehicle;
use crate::{keys, secrets, transport};

/// `provision --dir DIR --fleet-id F --vehicles N [--host MEMBER=HOST]...
/// [--days D]`: writes into a new directory `DIR` (mode `0700`) the fleet's
/// authority (`ca.pem`, and its key `ca.key`, to be kept offline), a
/// certificate and key for the world and every vehicle (valid for the hosts
/// given with `--host world=…` and `--host I=…`, several allowed per
/// member; `D` days, default 90) and a fresh fleet key (`fleet.key`). Every
/// file has mode `0600`. Prints what it wrote, never a key.
///
/// # Errors
/// Missing options, an existing directory, a host that is no DNS name or
/// IP address.
pub fn provision(mut a: Args) -> Result<()> {
    let dir: PathBuf = a
        .get("--dir")?
        .ok_or_else(|| Error::Args("provision needs --dir DIR".into()))?;
    let fleet: u64 = a
        .get("--fleet-id")?
        .ok_or_else(|| Error::Args("provision needs --fleet-id F".into()))?;
    let n: usize = a
        .get("--vehicles")?
        .ok_or_else(|| Error::Args("provision needs --vehicles N".into()))?;
    if n == 0 || n > control::MAX_VEHICLES {
        return Err(Error::Args(format!(
            "--vehicles must be 1 … {}",
            control::MAX_VEHICLES
        )));
    }
    let days: u64 = a.get("--days")?.unwrap_or(90);
    let mut hosts: Vec<(Member, String)> = Vec::new();
    for h in a.all("--host") {
        let (who, host) = h
            .split_once('=')
            .ok_or_else(|| Error::Args(format!("--host `{h}`: expected MEMBER=HOST")))?;
        let who = match who {
            "world" => Member::World,
            i => Member::Vehicle(
                i.parse()
                    .ok()
                    .filter(|&i: &usize| i < n)
                    .ok_or_else(|| Error::Args(format!("--host `{h}`: no member `{who}`")))?,
            ),
        };
        hosts.push((who, host.to_string()));
    }
    a.finish()?;
    let lifetime = Duration::from_secs(days.saturating_mul(24 * 3600));
    pki::create_private_dir(&dir)?;
    let hosts_of = |m: Member| {
        hosts
            .iter()
            .filter(|(w, _)| *w == m)
            .map(|(_, h)| h.clone())
            .collect()
    };
    let ca = pki::provision(&dir, fleet, n, lifetime, &hosts_of)?;
    pki::write_private(&dir.join("ca.key"), ca.key_pem().as_bytes())?;
    secrets::write_key_file(&dir.join("fleet.key"), &secrets::new_fleet_key()?)?;
    crate::out!(
        "{}: ca.pem, ca.key (keep offline), fleet.key, and for each of world, vehicle 0 … {}: \
         <name>.pem and <name>.key (names {} …), valid {days} days",
        dir.display(),
        n - 1,
        pki::common_name(fleet, Member::World)
    );
    Ok(())
}

/// `intrude`: an attacker holding some certificate of the fleet's
/// authority and some credentials (`launch --intruder`). It connects to the
/// given endpoints (no access control of its own, connections retried
/// every 100 ms), subscribes to `coopnav/**` and prints how many samples
/// reached it, and publishes every 50 ms:
///
/// * `--mode frames`: the frame of vehicle `--as-vehicle I` of its run
///   options and credentials, on the target fleet's frame key of vehicle I;
/// * `--mode end`: the unsealed end message of the first slice
///   (`c7 03 02`) and an end sealed under its own credentials, on vehicle
///   I's sense key.
///
/// It prints `ready` once a link is up and, in `frames` mode without
/// `--blocked`, once someone subscribes to what it publishes.
///
/// # Errors
/// Bad options, certificates or credentials; a node or Zenoh failure.
pub fn intrude(mut a: Args) -> Result<()> {
    let run = a.run_options()?;
    let target: u64 = a
        .get("--target-fleet")?
        .ok_or_else(|| Error::Args("intrude needs --target-fleet F".into()))?;
    let connect = a.all("--connect");
    let duration = Duration::from_secs_f64(a.get("--duration")?.unwrap_or(30.0_f64).max(0.0));
    let mode: String = a.get("--mode")?.unwrap_or_else(|| "frames".into());
    let me: usize = a.get("--as-vehicle")?.unwrap_or(0);
    let blocked = a.flag("--blocked");
    let files = a
        .tls_files()?
        .ok_or_else(|| Error::Args("intrude needs --tls-ca, --tls-cert, --tls-key".into()))?;
    let credentials = a.credential_args()?.load()?;
    a.finish()?;
    let (key, payloads) = match mode.as_str() {
        "frames" => {
            let config = run.config()?;
            let mut node = coopnav::Node::new(me, config.clone(), &credentials)?;
            let mut frame = None;
            for k in 1..=config.n_vehicles as u64 {
                let out = node.step(coopnav::SlotInput {
                    k,
                    ..coopnav::SlotInput::default()
                })?;
                if let Some(f) = out.broadcast {
                    frame = Some(f);
                    break;
                }
            }
            let frame = frame
                .ok_or_else(|| Error::Protocol("the intruder's node did not broadcast".into()))?;
            (keys::frame(target, me), vec![frame])
        }
        "end" => {
            let auth = control::control_auth(&credentials, target);
            let sealed = Sealer::new(auth, Member::World).seal(
                Stream::Sense,
                Some(Member::Vehicle(me)),
                &ToVehicle::End.encode(),
            );
            (
                keys::sense(target, me),
                vec![vec![0xC7, 0x03, 0x02], sealed],
            )
        }
        m => return Err(Error::Args(format!("--mode `{m}`: frames or end"))),
    };
    let tls = TlsIdentity::load_any(&files)?;
    let mut config = transport::peer_config(&[], &connect, &tls, None)?;
    config
        .insert_json5(
            "connect/retry",
            "{ period_init_ms: 100, period_max_ms: 200 }",
        )
        .map_err(Error::zenoh)?;
    let session = zenoh::open(config).wait().map_err(Error::zenoh)?;
    // What reaches it from others (its own publications excluded), and
    // the first key it came on.
    let heard = Arc::new(AtomicU64::new(0));
    let first_key: Arc<Mutex<Option<String>>> = Arc::default();
    let _sub = {
        let heard = Arc::clone(&heard);
        let first_key = Arc::clone(&first_key);
        session
            .declare_subscriber("coopnav/**")
            .allowed_origin(zenoh::sample::Locality::Remote)
            .callback(move |sample| {
                heard.fetch_add(1, Ordering::Relaxed);
                if let Ok(mut k) = first_key.lock() {
                    k.get_or_insert_with(|| sample.key_expr().as_str().to_string());
                }
            })
            .wait()
            .map_err(Error::zenoh)?
    };
    let publisher = session
        .declare_publisher(key)
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .wait()
        .map_err(Error::zenoh)?;
    let end = Instant::now() + duration;
    let linked = || session.info().peers_zid().wait().next().is_some();
    let wait_matching = mode == "frames" && !blocked;
    loop {
        let matched = || {
            publisher
                .matching_status()
                .wait()
                .map(|m| m.matching())
                .unwrap_or(false)
        };
        if linked() && (!wait_matching || matched()) {
            break;
        }
        if Instant::now() > end {
            return Err(Error::Timeout("the intruder never got a link".into()));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    crate::out!("ready");
    let mut shown = 0;
    let mut last_shown: Option<Instant> = None;
    while Instant::now() < end {
        for p in &payloads {
            publisher.put(p.clone()).wait().map_err(Error::zenoh)?;
        }
        std::thread::sleep(Duration::from_millis(50));
        let now = heard.load(Ordering::Relaxed);
        if now != shown && last_shown.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
            let first = first_key
                .lock()
                .ok()
                .and_then(|k| k.clone())
                .unwrap_or_default();
            crate::out!(
                "intruder: has received {now} samples on coopnav/** (the first on {first})"
            );
            shown = now;
            last_shown = Some(Instant::now());
        }
    }
    Ok(())
}
