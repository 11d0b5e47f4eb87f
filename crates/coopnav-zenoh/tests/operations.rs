//! The operator's recipes of `docs/deployment.md`, run as tests on
//! 127.0.0.1 with the built binary: processes started by hand in any order,
//! `kill -9` of a vehicle and a restart by hand with no plan, SIGTERM to each
//! role, a misconfigured vehicle refused, and the exit status of every
//! outcome. Every wait is bounded, and a guard kills whatever is left.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coopnav_zenoh::world::Summary;

const EXE: &str = env!("CARGO_BIN_EXE_coopnav-zenoh");
const SIGINT: i32 = 2;
const SIGTERM: i32 = 15;

/// A short loss-tolerant AUV run (small sets keep the debug build fast).
fn tolerant(steps: u64) -> Vec<String> {
    let mut a = paper(steps);
    a.push("--loss-tolerant".into());
    a
}

/// The same in the paper mode.
fn paper(steps: u64) -> Vec<String> {
    ["--config", "auv", "--n-max", "6", "--seed", "3", "--steps"]
        .iter()
        .map(|s| s.to_string())
        .chain([steps.to_string()])
        .collect()
}

/// A process and what it printed so far.
struct Proc {
    child: Child,
    out: Arc<Mutex<String>>,
    err: Arc<Mutex<String>>,
    status: Option<i32>,
}

fn capture(from: Option<impl Read + Send + 'static>) -> Arc<Mutex<String>> {
    let buf = Arc::new(Mutex::new(String::new()));
    if let Some(mut r) = from {
        let b = Arc::clone(&buf);
        std::thread::spawn(move || {
            let mut chunk = [0u8; 4096];
            while let Ok(n) = r.read(&mut chunk) {
                if n == 0 {
                    break;
                }
                b.lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&chunk[..n]));
            }
        });
    }
    buf
}

impl Proc {
    fn spawn(args: &[String]) -> Proc {
        let mut child = Command::new(EXE)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let out = capture(child.stdout.take());
        let err = capture(child.stderr.take());
        Proc {
            child,
            out,
            err,
            status: None,
        }
    }

    fn out(&self) -> String {
        self.out.lock().unwrap().clone()
    }

    fn err(&self) -> String {
        self.err.lock().unwrap().clone()
    }

    /// Waits until standard output contains `what`.
    fn wait_for(&self, what: &str, within: Duration) {
        let until = Instant::now() + within;
        while !self.out().contains(what) {
            assert!(
                Instant::now() < until,
                "no `{what}` within {within:?}:\n{}\n{}",
                self.out(),
                self.err()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The exit status, waiting at most `within`.
    fn wait(&mut self, within: Duration) -> i32 {
        if let Some(s) = self.status {
            return s;
        }
        let until = Instant::now() + within;
        loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                // Let the readers take the last bytes.
                std::thread::sleep(Duration::from_millis(100));
                let code = s.code().unwrap_or(-1);
                self.status = Some(code);
                return code;
            }
            assert!(
                Instant::now() < until,
                "still running after {within:?}:\n{}\n{}",
                self.out(),
                self.err()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn signal(&self, sig: i32) {
        use rustix::process::{Pid, Signal, kill_process};
        let s = if sig == SIGINT {
            Signal::INT
        } else {
            Signal::TERM
        };
        kill_process(Pid::from_child(&self.child), s).unwrap();
    }
}

/// A fleet started by hand: its certificates, key and mission in a
/// directory of its own, one endpoint per process, and every process it
/// started (killed when the test ends, however it ends).
struct Fleet {
    dir: PathBuf,
    mission: String,
    ports: Vec<u16>,
    run: Vec<String>,
    procs: Vec<Proc>,
}

impl Fleet {
    fn new(name: &str, run: Vec<String>) -> Fleet {
        let dir = std::env::temp_dir().join(format!("coopnav-ops-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let pki = dir.join("pki");
        let mut args: Vec<String> = ["provision", "--dir", pki.to_str().unwrap()]
            .iter()
            .map(|s| s.to_string())
            .collect();
        args.extend(["--fleet-id", "0", "--vehicles", "4"].map(String::from));
        for m in ["world", "0", "1", "2", "3"] {
            args.extend(["--host".to_string(), format!("{m}=127.0.0.1")]);
        }
        std::fs::create_dir_all(&dir).unwrap();
        let ok = Command::new(EXE).args(&args).output().unwrap();
        assert!(ok.status.success(), "{ok:?}");
        let m = Command::new(EXE).arg("mission").output().unwrap();
        let mission = String::from_utf8(m.stdout).unwrap().trim().to_string();
        Fleet {
            dir,
            mission,
            ports: coopnav_zenoh::transport::free_ports(5).unwrap(),
            run,
            procs: Vec::new(),
        }
    }

    fn endpoint(&self, p: usize) -> String {
        format!("quic/127.0.0.1:{}", self.ports[p])
    }

    fn security(&self, member: &str) -> Vec<String> {
        let f = |s: &str| self.dir.join("pki").join(s).to_str().unwrap().to_string();
        vec![
            "--tls-ca".into(),
            f("ca.pem"),
            "--tls-cert".into(),
            f(&format!("{member}.fleet-0.coopnav.pem")),
            "--tls-key".into(),
            f(&format!("{member}.fleet-0.coopnav.key")),
            "--key-file".into(),
            f("fleet.key"),
            "--mission".into(),
            self.mission.clone(),
        ]
    }

    fn file(&self, name: &str) -> String {
        self.dir.join(name).to_str().unwrap().to_string()
    }

    /// The world's command line.
    fn world_args(&self, extra: &[&str]) -> Vec<String> {
        let mut a = vec!["world".to_string()];
        a.extend(self.run.iter().cloned());
        a.extend(self.security("world"));
        a.extend(["--listen".to_string(), self.endpoint(0)]);
        a.extend(["--summary".to_string(), self.file("summary.json")]);
        a.extend(["--log".to_string(), self.file("slots.jsonl")]);
        a.extend(["--join-timeout", "20", "--slot-timeout", "20"].map(String::from));
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    }

    /// Vehicle `i`'s command line, as `docs/deployment.md` gives it.
    fn vehicle_args(&self, i: usize, extra: &[&str]) -> Vec<String> {
        let mut a = vec!["vehicle".to_string(), "--id".into(), i.to_string()];
        a.extend(self.run.iter().cloned());
        a.extend(self.security(&format!("vehicle-{i}")));
        a.extend(["--listen".to_string(), self.endpoint(1 + i)]);
        a.extend(["--connect".to_string(), self.endpoint(0)]);
        for j in 0..i {
            a.extend(["--connect".to_string(), self.endpoint(1 + j)]);
        }
        a.extend(["--state-file".to_string(), self.state_file(i)]);
        a.extend(["--idle-timeout", "30"].map(String::from));
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    }

    fn state_file(&self, i: usize) -> String {
        self.file(&format!("vehicle-{i}.state.json"))
    }

    fn start(&mut self, args: Vec<String>) -> usize {
        self.procs.push(Proc::spawn(&args));
        self.procs.len() - 1
    }

    fn summary(&self) -> Summary {
        serde_json::from_str(&std::fs::read_to_string(self.file("summary.json")).unwrap()).unwrap()
    }
}

impl Drop for Fleet {
    fn drop(&mut self) {
        for p in &mut self.procs {
            let _ = p.child.kill();
            let _ = p.child.wait();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

const SHORT: Duration = Duration::from_secs(15);
const LONG: Duration = Duration::from_secs(90);

fn strings(s: &[&str]) -> Vec<String> {
    s.iter().map(|x| x.to_string()).collect()
}

#[test]
fn invalid_options_exit_with_the_invalid_option_code_and_name_the_option() {
    let cases: &[(&[&str], &str)] = &[
        (&["launch", "--skip", "9"], "--skip 9"),
        (
            &["launch", "--loss-tolerant", "--restart", "9:4:7"],
            "--restart 9:4:7",
        ),
        (&["launch", "--restart", "2:4:7"], "loss-tolerant"),
        (
            &["launch", "--loss-tolerant", "--restart", "2:7:4"],
            "--restart 2:7:4",
        ),
        (&["launch", "--slot-timeout", "0"], "--slot-timeout"),
        (&["launch", "--loss", "2"], "--loss"),
        (&["launch", "--bogus", "1"], "--bogus"),
        (
            &[
                "world",
                "--listen",
                "quic/127.0.0.1:9",
                "--join-timeout",
                "-1",
            ],
            "--join-timeout",
        ),
        (
            &["vehicle", "--id", "9", "--connect", "quic/127.0.0.1:9"],
            "--id 9",
        ),
    ];
    for (args, named) in cases {
        let out = Command::new(EXE).args(*args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(named),
            "{args:?} does not name `{named}`: {err}"
        );
    }
}

#[test]
fn timeouts_and_a_failed_containment_have_their_own_exit_codes() {
    let mut fleet = Fleet::new("codes", tolerant(6));
    // Nobody comes: the world's join timeout (5).
    let w = fleet.start(fleet.world_args(&["--join-timeout", "1"]));
    // No world: the vehicle's idle timeout (5).
    let mut v = fleet.vehicle_args(0, &["--idle-timeout", "1"]);
    if let Some(e) = v.iter_mut().skip_while(|a| *a != "--connect").nth(1) {
        *e = "quic/127.0.0.1:9".into();
    }
    let v = fleet.start(v);
    assert_eq!(fleet.procs[w].wait(SHORT), 5);
    assert!(fleet.procs[w].err().contains("--join-timeout 1 s elapsed"));
    assert_eq!(fleet.procs[v].wait(SHORT), 5);
    assert!(
        fleet.procs[v].err().contains("--idle-timeout 1 s elapsed"),
        "{}",
        fleet.procs[v].err()
    );
    // An observer that assumes a disturbance 100 times smaller than the
    // vehicles': its sets lose the truth (3).
    let toml = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/configs/auv.toml"),
    )
    .unwrap()
    .replace("disturbance = 0.1 ", "disturbance = 0.001 ");
    let file = fleet.file("tight.toml");
    std::fs::write(&file, toml).unwrap();
    let out = Command::new(EXE)
        .args(strings(&[
            "launch", "--config", &file, "--n-max", "6", "--steps", "6", "--quiet",
        ]))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn started_in_any_order_a_vehicle_stopped_by_sigterm_is_lost() {
    let mut fleet = Fleet::new("order", tolerant(14));
    // Vehicles 2 and 0 before the world, 1 and 3 after it.
    let v2 = fleet.start(fleet.vehicle_args(2, &[]));
    let v0 = fleet.start(fleet.vehicle_args(0, &[]));
    let w = fleet.start(fleet.world_args(&[]));
    fleet.procs[w].wait_for("ready", SHORT);
    let v1 = fleet.start(fleet.vehicle_args(1, &[]));
    let v3 = fleet.start(fleet.vehicle_args(3, &[]));
    fleet.procs[w].wait_for("slot   3/", LONG);
    fleet.procs[v3].signal(SIGTERM);
    assert_eq!(fleet.procs[v3].wait(SHORT), 128 + SIGTERM);
    // The run ends with vehicle 3 lost for good: 4.
    assert_eq!(fleet.procs[w].wait(LONG), 4, "{}", fleet.procs[w].out());
    for v in [v0, v1, v2] {
        assert_eq!(fleet.procs[v].wait(SHORT), 0, "{}", fleet.procs[v].err());
    }
    let s = fleet.summary();
    assert_eq!(s.started, vec![0, 1, 2, 3]);
    assert_eq!(s.lost, vec![3]);
    assert_eq!(s.lost_at_end, vec![3]);
    assert_eq!(s.containment_outside, 0);
    assert!(s.containment_checks > 0);
    assert!(fleet.procs[w].out().contains("vehicle 3 stopped"));
}

#[test]
fn sigterm_to_the_world_ends_the_run_for_every_process() {
    let mut fleet = Fleet::new("world-term", tolerant(500));
    let w = fleet.start(fleet.world_args(&[]));
    fleet.procs[w].wait_for("ready", SHORT);
    let vehicles: Vec<usize> = (0..4)
        .map(|i| fleet.start(fleet.vehicle_args(i, &[])))
        .collect();
    fleet.procs[w].wait_for("slot   3/", LONG);
    fleet.procs[w].signal(SIGTERM);
    assert_eq!(fleet.procs[w].wait(SHORT), 128 + SIGTERM);
    // Every vehicle was told the run is over.
    for v in vehicles {
        assert_eq!(fleet.procs[v].wait(SHORT), 0, "{}", fleet.procs[v].err());
    }
    let s = fleet.summary();
    assert_eq!(s.stopped_by, Some(SIGTERM));
    assert!(s.slots >= 3 && s.slots < 500);
    assert_eq!(s.containment_outside, 0);
    let log = std::fs::read_to_string(fleet.file("slots.jsonl")).unwrap();
    assert_eq!(log.lines().count() as u64, s.slots);
}

/// The processes whose parent is `pid`.
fn children_of(pid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Some(p) = e.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{p}/stat")) else {
            continue;
        };
        // `pid (comm) state ppid …`, and comm may hold spaces.
        let after = stat.rsplit_once(')').map_or("", |(_, r)| r);
        let ppid = after.split_whitespace().nth(1).and_then(|s| s.parse().ok());
        if ppid == Some(pid) {
            out.push(p);
        }
    }
    out
}

#[test]
fn sigterm_to_launch_stops_and_reaps_every_child() {
    let dir = std::env::temp_dir().join(format!("coopnav-ops-{}-launch", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let summary = dir.join("summary.json");
    let mut args = vec!["launch".to_string()];
    args.extend(tolerant(500));
    args.extend(["--summary".to_string(), summary.to_str().unwrap().into()]);
    let mut launch = Proc::spawn(&args);
    launch.wait_for("slot   3/", LONG);
    let children = children_of(launch.child.id());
    assert_eq!(children.len(), 5, "world and 4 vehicles: {children:?}");
    launch.signal(SIGTERM);
    let code = launch.wait(Duration::from_secs(40));
    let left: Vec<u32> = children
        .iter()
        .copied()
        .filter(|p| Path::new(&format!("/proc/{p}")).exists())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(code, 128 + SIGTERM, "{}\n{}", launch.out(), launch.err());
    assert!(left.is_empty(), "orphans: {left:?}");
    assert!(launch.out().contains("stopped by signal 15"));
    assert!(!launch.err().contains("panicked"), "{}", launch.err());
}

#[test]
fn kill_9_and_a_restart_by_hand_rejoin_soundly_with_no_plan() {
    restart_by_hand("restart", 70, "slot   8/", &[], &[]);
}

#[test]
fn kill_9_and_a_restart_by_hand_rejoin_soundly_in_real_time() {
    // 50 slots of 0.5 s; the rejoin took 7–11 s after the restart on
    // 127.0.0.1 (the links to the dead process expire first).
    let frame = ["--frame-timeout", "0.25"];
    restart_by_hand("restart-rt", 50, "slot   4/", &["--realtime"], &frame);
}

/// Vehicle 2 killed with SIGKILL once the world prints `at`, and started
/// again by hand with the same command line: it rejoins by itself.
fn restart_by_hand(name: &str, steps: u64, at: &str, world: &[&str], vehicle: &[&str]) {
    let mut fleet = Fleet::new(name, tolerant(steps));
    let w = fleet.start(fleet.world_args(world));
    fleet.procs[w].wait_for("ready", SHORT);
    let vehicles: Vec<usize> = (0..4)
        .map(|i| fleet.start(fleet.vehicle_args(i, vehicle)))
        .collect();
    fleet.procs[w].wait_for(at, LONG);
    // `kill -9`, then the same command line again.
    let v2 = vehicles[2];
    fleet.procs[v2].child.kill().unwrap();
    fleet.procs[v2].wait(SHORT);
    let state = std::fs::read_to_string(fleet.state_file(2)).unwrap();
    let again = fleet.start(fleet.vehicle_args(2, vehicle));
    assert_eq!(fleet.procs[w].wait(LONG), 0, "{}", fleet.procs[w].out());
    for v in [vehicles[0], vehicles[1], vehicles[3], again] {
        assert_eq!(fleet.procs[v].wait(SHORT), 0, "{}", fleet.procs[v].err());
    }
    let s = fleet.summary();
    assert_eq!(s.rejoined, vec![2], "{}", fleet.procs[w].out());
    assert!(s.lost_at_end.is_empty());
    assert_eq!(s.containment_outside, 0, "a rejoined set lost the truth");
    assert!(s.containment_checks > 0);
    assert!(
        fleet.procs[again]
            .err()
            .contains("tightened by its state file"),
        "{}",
        fleet.procs[again].err()
    );
    // The state file: private, the mission and where the key is, never the key.
    let key = std::fs::read_to_string(fleet.dir.join("pki/fleet.key")).unwrap();
    assert!(state.contains(&fleet.mission) && state.contains("fleet.key"));
    assert!(!state.contains(key.trim()));
    use std::os::unix::fs::PermissionsExt;
    let mode = std::fs::metadata(fleet.state_file(2))
        .unwrap()
        .permissions()
        .mode();
    assert_eq!(mode & 0o777, 0o600);
}

#[test]
fn misconfigured_and_unjoinable_vehicles_are_refused_at_once() {
    let mut fleet = Fleet::new("refused", paper(24));
    let w = fleet.start(fleet.world_args(&["--join-timeout", "8"]));
    fleet.procs[w].wait_for("ready", SHORT);
    for i in 0..3 {
        fleet.start(fleet.vehicle_args(i, &[]));
    }
    // Another configuration: refused by the world, exit 6.
    let bad = fleet.start(fleet.vehicle_args(3, &["--n-max", "5"]));
    assert_eq!(fleet.procs[bad].wait(SHORT), 6);
    assert!(fleet.procs[bad].err().contains("refuses vehicle 3"));
    // Another fleet id with this fleet's certificate: exit 2 before any link.
    let other = fleet.start(fleet.vehicle_args(3, &["--fleet-id", "1"]));
    assert_eq!(fleet.procs[other].wait(SHORT), 2);
    assert!(fleet.procs[other].err().contains("--fleet-id"));
    // A late vehicle in the paper mode cannot join: told why, exit 6.
    fleet.procs[w].wait_for("slot   3/", LONG);
    let late = fleet.start(fleet.vehicle_args(3, &[]));
    assert_eq!(fleet.procs[late].wait(SHORT), 6);
    assert!(
        fleet.procs[late].err().contains("paper mode"),
        "{}",
        fleet.procs[late].err()
    );
    // The run itself is fine: a vehicle that never started is no failure.
    assert_eq!(fleet.procs[w].wait(LONG), 0, "{}", fleet.procs[w].out());
    let s = fleet.summary();
    assert_eq!(s.refused, vec![3]);
    assert_eq!(s.never_started, vec![3]);
}
