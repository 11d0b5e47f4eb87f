//! The run options shared by the world, the vehicles and `launch`, and their
//! command-line form.
//!
//! A run is one of `scenarios`' experiments (`--config auv|drone|FILE`, the
//! same built-in files and TOML format as `scenarios run --config`), with the
//! same few changes `scenarios run` allows: seed, observers (the first
//! driving, the others shadow fleets), length, independent loss. The world
//! builds the truth from it exactly as `scenarios run` does
//! ([`scenarios::run::harness_parts`]); each vehicle takes only its fleet
//! configurations (one per observer) and launch plan from it.

use std::time::Duration;

use coopnav::{FleetConfig, SyncMode, Variant};
use coopnav_sim::{BoxedVehicle, Restart, SimSetup};
use scenarios::ScenarioConfig;
use scenarios::config::{LinkMode, Source};

use crate::error::{Error, Result};
use crate::pki::{Member, TlsFiles, TlsIdentity, common_name};
use crate::secrets::{CredentialArgs, Security};

/// Everything that defines a run. The world and every vehicle must be given
/// the same options: each derives the fleet configuration from them (a real
/// vehicle would have it in its own configuration files), and the frame
/// fingerprint rejects frames of a differently configured node.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The experiment: `auv`, `drone` (the built-in files of `scenarios`) or
    /// a path to a `scenarios` TOML file.
    pub config: String,
    /// The observers (default: the file's `variants`): the first drives
    /// the vehicles, the others run as shadow fleets on the same trajectory
    /// (as `scenarios run --variant`).
    pub variants: Vec<Variant>,
    /// Seed of the world's generators (default: the file's): truth `seed`,
    /// noise `seed ^ NOISE_SALT`, links `seed ^ LINK_SALT`, as in
    /// [`coopnav_sim`].
    pub seed: Option<u64>,
    /// Slots to run (default: the file's `steps`).
    pub steps: Option<u64>,
    /// Independent frame loss probability per receiver and slot, replacing
    /// the file's `[link]` loss and bursts (as `scenarios run --loss`; > 0
    /// runs the loss-tolerant mode).
    pub loss: Option<f64>,
    /// Force the loss-tolerant mode (`link.mode = "tolerant"`).
    pub loss_tolerant: bool,
    /// Override of `fleet.n_max` (smaller is faster).
    pub n_max: Option<usize>,
    /// The fleet id ([`FleetConfig::fleet_id`], part of every key expression).
    pub fleet_id: u64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            config: "auv".into(),
            variants: Vec::new(),
            seed: None,
            steps: None,
            loss: None,
            loss_tolerant: false,
            n_max: None,
            fleet_id: 0,
        }
    }
}

/// A run resolved from its options: the scenario file with the changes,
/// validated, and what `scenarios run` derives from it.
#[derive(Debug, Clone)]
pub struct Resolved {
    /// The scenario, with the options applied.
    pub scenario: ScenarioConfig,
    /// How `scenarios run` would run it (one thread: results do not depend
    /// on it).
    pub run: scenarios::RunOptions,
    /// The nodes' configuration of the driving observer (with the fleet id).
    pub fleet: FleetConfig,
    /// The shadow observers, in the order of the file's `variants`.
    pub shadows: Vec<Variant>,
    /// How summaries name the configuration.
    pub describe: String,
}

impl Resolved {
    /// Slots to run.
    pub fn steps(&self) -> u64 {
        self.run.steps
    }

    /// Number of fleets: the driving one and the shadows.
    pub fn n_fleets(&self) -> usize {
        1 + self.shadows.len()
    }

    /// The configuration of fleet `f` (0: driving, `f ≥ 1`: shadow `f`):
    /// the driving one with the observer changed, as
    /// [`coopnav_sim::SimFleet`] builds its shadow fleets.
    pub fn fleet_config(&self, f: usize) -> FleetConfig {
        let variant = match f {
            0 => self.fleet.variant,
            f => self.shadows[f - 1],
        };
        FleetConfig {
            variant,
            ..self.fleet.clone()
        }
    }

    /// The harness setup and the truth's vehicle models, exactly as
    /// `scenarios run` builds them ([`scenarios::run::harness_parts`]).
    ///
    /// # Errors
    /// [`Error::Args`] if a vehicle model cannot be built.
    pub fn world(&self) -> Result<(SimSetup, Vec<BoxedVehicle>)> {
        scenarios::run::harness_parts(&self.scenario, &self.run, self.fleet.clone(), &self.shadows)
            .map_err(|e| Error::Args(e.to_string()))
    }
}

impl Resolved {
    /// Checks that `i` names a vehicle of the fleet (`option` names where it
    /// came from, for the message).
    ///
    /// # Errors
    /// [`Error::Args`] naming `option`.
    pub fn check_vehicle(&self, option: &str, i: usize) -> Result<()> {
        let n = self.fleet.n_vehicles;
        if i >= n {
            return Err(Error::Args(format!(
                "`{option} {i}`: the fleet has {n} vehicles (0 … {})",
                n - 1
            )));
        }
        Ok(())
    }

    /// Whether the run is in the loss-tolerant mode (the only one a vehicle
    /// can join or rejoin in: [`coopnav::Node::join`]).
    pub fn loss_tolerant(&self) -> bool {
        matches!(self.fleet.sync, SyncMode::LossTolerant { .. })
    }

    /// Checks planned restarts against the run: an existing vehicle, at
    /// most one restart per vehicle, `UP` within the run, and the
    /// loss-tolerant mode.
    ///
    /// # Errors
    /// [`Error::Args`] naming the `--restart` at fault.
    pub fn check_restarts(&self, restarts: &[Restart]) -> Result<()> {
        for (i, r) in restarts.iter().enumerate() {
            let up = r.up_at.unwrap_or(0);
            let name = format!("--restart {}:{}:{up}", r.vehicle, r.down_from);
            let n = self.fleet.n_vehicles;
            if r.vehicle >= n {
                return Err(Error::Args(format!(
                    "`{name}`: the fleet has {n} vehicles (0 … {})",
                    n - 1
                )));
            }
            if !self.loss_tolerant() {
                return Err(Error::Args(format!(
                    "`{name}`: a restarted vehicle rejoins with Node::join, which needs the \
                     loss-tolerant mode (--loss-tolerant, --loss P > 0, or link.mode = \"tolerant\")"
                )));
            }
            if up > self.steps() {
                return Err(Error::Args(format!(
                    "`{name}`: UP is after the last slot ({})",
                    self.steps()
                )));
            }
            if restarts[..i].iter().any(|o| o.vehicle == r.vehicle) {
                return Err(Error::Args(format!(
                    "`{name}`: vehicle {} is restarted twice",
                    r.vehicle
                )));
            }
        }
        Ok(())
    }
}

/// `I:DOWN:UP`: vehicle I is killed at slot DOWN and restarted at slot UP,
/// with a 1 m own prior and the operating area `(0, 0) ± 100 m`
/// ([`Resolved::check_restarts`] checks it against the run).
///
/// # Errors
/// [`Error::Args`] naming the option.
pub fn parse_restart(s: &str) -> Result<Restart> {
    let bad = |why: &str| Error::Args(format!("`--restart {s}`: {why}"));
    let p: Vec<&str> = s.split(':').collect();
    let [v, down, up] = p.as_slice() else {
        return Err(bad("expected I:DOWN:UP"));
    };
    let number = |t: &str| t.parse::<u64>().map_err(|e| bad(&format!("`{t}`: {e}")));
    let (vehicle, down, up) = (number(v)?, number(down)?, number(up)?);
    if down < 2 || up <= down {
        return Err(bad("needs 2 ≤ DOWN < UP"));
    }
    Ok(Restart {
        vehicle: usize::try_from(vehicle).map_err(|e| bad(&e.to_string()))?,
        down_from: down,
        up_at: Some(up),
        own_radius: 1.0,
        area: ([0.0, 0.0], 100.0),
    })
}

impl RunOptions {
    /// The options applied to their scenario file, validated.
    ///
    /// # Errors
    /// [`Error::Args`] for a file that cannot be read or an invalid
    /// configuration.
    pub fn resolve(&self) -> Result<Resolved> {
        let source = Source::parse(&self.config);
        let bad = |e: scenarios::ScenarioError| Error::Args(e.to_string());
        let mut cfg = source.parse_config().map_err(bad)?;
        if let Some(seed) = self.seed {
            cfg.seed = seed;
        }
        if !self.variants.is_empty() {
            cfg.variants = self.variants.clone();
        }
        if let Some(p) = self.loss {
            if !(0.0..=1.0).contains(&p) {
                return Err(Error::Args(format!("--loss must be in [0, 1], got {p}")));
            }
            cfg.link.loss = p;
            cfg.link.bursts = None;
            if p > 0.0 {
                cfg.link.mode = Some(LinkMode::Tolerant);
            }
        }
        if self.loss_tolerant {
            cfg.link.mode = Some(LinkMode::Tolerant);
        }
        if let Some(n) = self.n_max {
            cfg.fleet.n_max = n;
        }
        if let Some(k) = self.steps {
            cfg.steps = k;
        }
        cfg.validate()
            .map_err(|e| Error::Args(e.in_file(source.path()).to_string()))?;
        let mut run = scenarios::RunOptions::from_config(&cfg, false);
        run.threads = 1;
        run.set_step = None;
        let variants = cfg.variant_list();
        let Some((&variant, shadows)) = variants.split_first() else {
            return Err(Error::Args("the configuration has no observer".into()));
        };
        if shadows.len() > 15 {
            return Err(Error::Args("at most 16 observers".into()));
        }
        let mut fleet = cfg.run_fleet_config(variant).map_err(bad)?;
        fleet.fleet_id = self.fleet_id;
        if fleet.n_vehicles > crate::control::MAX_VEHICLES {
            return Err(Error::Args(format!(
                "the Zenoh transport addresses at most {} vehicles",
                crate::control::MAX_VEHICLES
            )));
        }
        fleet.validate().map_err(|e| Error::Args(e.to_string()))?;
        Ok(Resolved {
            scenario: cfg,
            run,
            fleet,
            shadows: shadows.to_vec(),
            describe: source.describe(),
        })
    }

    /// The fleet configuration.
    ///
    /// # Errors
    /// As [`RunOptions::resolve`].
    pub fn config(&self) -> Result<FleetConfig> {
        Ok(self.resolve()?.fleet)
    }

    /// These options as command-line arguments (what `launch` passes on).
    pub fn to_args(&self) -> Vec<String> {
        let mut a = vec![
            "--config".to_string(),
            self.config.clone(),
            "--fleet-id".into(),
            self.fleet_id.to_string(),
        ];
        let mut push = |k: &str, v: Option<String>| {
            if let Some(v) = v {
                a.push(k.to_string());
                a.push(v);
            }
        };
        if !self.variants.is_empty() {
            let names: Vec<&str> = self.variants.iter().map(|v| variant_arg(*v)).collect();
            push("--variant", Some(names.join(",")));
        }
        push("--seed", self.seed.map(|v| v.to_string()));
        push("--steps", self.steps.map(|v| v.to_string()));
        // `{:?}` of an f64 parses back to the same value.
        push("--loss", self.loss.map(|v| format!("{v:?}")));
        push("--n-max", self.n_max.map(|v| v.to_string()));
        if self.loss_tolerant {
            a.push("--loss-tolerant".into());
        }
        a
    }
}

/// The `--variant` name of an observer.
fn variant_arg(v: Variant) -> &'static str {
    match v {
        Variant::Ccg => "ccg",
        Variant::ConstrainedZonotope => "cz",
        Variant::NonCooperative => "noncoop",
    }
}

/// A parsed command line: `--key value` pairs and `--flag`s.
#[derive(Debug, Clone, Default)]
pub struct Args {
    pairs: Vec<(String, Option<String>)>,
    used: Vec<bool>,
}

/// Flags that take no value.
const FLAGS: &[&str] = &[
    "--loss-tolerant",
    "--realtime",
    "--clocked",
    "--quiet",
    "--join",
    "--blocked",
];

impl Args {
    /// Splits `args` (without the program name and subcommand).
    ///
    /// # Errors
    /// [`Error::Args`] for a stray value or an option missing its value.
    pub fn parse(args: &[String]) -> Result<Args> {
        let mut pairs = Vec::new();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            if !a.starts_with("--") {
                return Err(Error::Args(format!("unexpected argument `{a}`")));
            }
            if FLAGS.contains(&a.as_str()) {
                pairs.push((a.clone(), None));
            } else {
                let v = it
                    .next()
                    .ok_or_else(|| Error::Args(format!("`{a}` needs a value")))?;
                pairs.push((a.clone(), Some(v.clone())));
            }
        }
        let used = vec![false; pairs.len()];
        Ok(Args { pairs, used })
    }

    /// Whether `--name` was given (marks it used).
    pub fn flag(&mut self, name: &str) -> bool {
        let mut found = false;
        for (i, (k, _)) in self.pairs.iter().enumerate() {
            if k == name {
                self.used[i] = true;
                found = true;
            }
        }
        found
    }

    /// Every value of `--name`, in order (marks them used).
    pub fn all(&mut self, name: &str) -> Vec<String> {
        let mut out = Vec::new();
        for (i, (k, v)) in self.pairs.iter().enumerate() {
            if k == name {
                self.used[i] = true;
                if let Some(v) = v {
                    out.push(v.clone());
                }
            }
        }
        out
    }

    /// The last value of `--name`, parsed.
    ///
    /// # Errors
    /// [`Error::Args`] if it does not parse.
    pub fn get<T: std::str::FromStr>(&mut self, name: &str) -> Result<Option<T>>
    where
        T::Err: std::fmt::Display,
    {
        match self.all(name).pop() {
            None => Ok(None),
            Some(v) => v
                .parse()
                .map(Some)
                .map_err(|e| Error::Args(format!("`{name} {v}`: {e}"))),
        }
    }

    /// A duration in seconds (`--name S`, `default` when absent), which
    /// must be a positive finite number.
    ///
    /// # Errors
    /// [`Error::Args`] naming the option.
    pub fn seconds(&mut self, name: &str, default: f64) -> Result<Duration> {
        let s: f64 = self.get(name)?.unwrap_or(default);
        if !(s.is_finite() && s > 0.0) {
            return Err(Error::Args(format!(
                "`{name} {s}`: needs a positive number of seconds"
            )));
        }
        Duration::try_from_secs_f64(s).map_err(|e| Error::Args(format!("`{name} {s}`: {e}")))
    }

    /// The run options (`--config`, `--variant`, `--seed`, `--steps`,
    /// `--loss`, `--loss-tolerant`, `--n-max`, `--fleet-id`).
    ///
    /// # Errors
    /// [`Error::Args`] for an unknown variant or a value that does not parse.
    pub fn run_options(&mut self) -> Result<RunOptions> {
        let d = RunOptions::default();
        // Repeated or comma-separated, as `scenarios run --variant`.
        let mut variants = Vec::new();
        for v in self.all("--variant") {
            for name in v.split(',').map(str::trim) {
                variants.push(match name {
                    "ccg" => Variant::Ccg,
                    "cz" => Variant::ConstrainedZonotope,
                    "noncoop" => Variant::NonCooperative,
                    other => {
                        return Err(Error::Args(format!(
                            "unknown --variant `{other}` (ccg, cz or noncoop)"
                        )));
                    }
                });
            }
        }
        Ok(RunOptions {
            config: self.get("--config")?.unwrap_or(d.config),
            variants,
            seed: self.get("--seed")?,
            steps: self.get("--steps")?,
            loss: self.get("--loss")?,
            loss_tolerant: self.flag("--loss-tolerant"),
            n_max: self.get("--n-max")?,
            fleet_id: self.get("--fleet-id")?.unwrap_or(d.fleet_id),
        })
    }

    /// The TLS files (`--tls-ca`, `--tls-cert`, `--tls-key`), all three or
    /// none.
    ///
    /// # Errors
    /// [`Error::Args`] when only some are given.
    pub fn tls_files(&mut self) -> Result<Option<TlsFiles>> {
        let ca = self.get("--tls-ca")?;
        let cert = self.get("--tls-cert")?;
        let key = self.get("--tls-key")?;
        match (ca, cert, key) {
            (Some(ca), Some(cert), Some(key)) => Ok(Some(TlsFiles { ca, cert, key })),
            (None, None, None) => Ok(None),
            _ => Err(Error::Args(
                "give all of --tls-ca FILE --tls-cert FILE --tls-key FILE".into(),
            )),
        }
    }

    /// Where the fleet key and the mission id come from (`--key-file`,
    /// `--mission`; see [`crate::secrets`]).
    ///
    /// # Errors
    /// [`Error::Args`] for a value that does not parse.
    pub fn credential_args(&mut self) -> Result<CredentialArgs> {
        Ok(CredentialArgs {
            key_file: self.get("--key-file")?,
            mission: self.get("--mission")?,
        })
    }

    /// The security of a fleet member: its TLS identity (the files must name
    /// `member` of fleet `fleet`) and its credentials.
    ///
    /// # Errors
    /// [`Error::Args`] for missing options, [`Error::Tls`] for a certificate
    /// of another member or a key file others may read; as
    /// [`CredentialArgs::load`].
    pub fn security(&mut self, fleet: u64, member: Member) -> Result<Security> {
        let files = self.tls_files()?.ok_or_else(|| {
            Error::Args(
                "every link is TLS: give --tls-ca FILE --tls-cert FILE --tls-key FILE".into(),
            )
        })?;
        let tls = TlsIdentity::load(&files, &common_name(fleet, member))?;
        let credentials = self.credential_args()?.load()?;
        Ok(Security { tls, credentials })
    }

    /// Fails on any option that was not asked for.
    ///
    /// # Errors
    /// [`Error::Args`] naming the first unknown option.
    pub fn finish(&self) -> Result<()> {
        match self.pairs.iter().zip(&self.used).find(|(_, u)| !**u) {
            Some(((k, _), _)) => Err(Error::Args(format!("unknown option `{k}`"))),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(s: &[&str]) -> Vec<String> {
        s.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn options_round_trip_through_args() {
        let o = RunOptions {
            config: "drone".into(),
            variants: vec![Variant::ConstrainedZonotope, Variant::NonCooperative],
            seed: Some(99),
            steps: Some(7),
            loss: Some(0.1 + 0.2),
            loss_tolerant: true,
            n_max: Some(12),
            fleet_id: 5,
        };
        let mut a = Args::parse(&o.to_args()).unwrap();
        assert_eq!(a.run_options().unwrap(), o);
        a.finish().unwrap();
        let r = o.resolve().unwrap();
        assert_eq!(r.fleet.fleet_id, 5);
        assert_eq!(r.fleet.n_max, 12);
        assert_eq!(r.steps(), 7);
        assert_eq!(r.run.seed, 99);
        assert_eq!(r.fleet.variant, Variant::ConstrainedZonotope);
        assert_eq!(r.shadows, vec![Variant::NonCooperative]);
        // The file's observers by default, the first driving.
        let r = RunOptions::default().resolve().unwrap();
        assert_eq!(r.fleet.variant, Variant::Ccg);
        assert_eq!(r.shadows, vec![Variant::ConstrainedZonotope]);
        assert_eq!(r.fleet_config(1).variant, Variant::ConstrainedZonotope);
        let mut a =
            Args::parse(&strings(&["--variant", "cz", "--variant", "ccg,noncoop"])).unwrap();
        assert_eq!(
            a.run_options().unwrap().variants,
            vec![
                Variant::ConstrainedZonotope,
                Variant::Ccg,
                Variant::NonCooperative
            ]
        );
    }

    #[test]
    fn restarts_and_vehicles_are_checked_against_the_run() {
        let tolerant = RunOptions {
            loss_tolerant: true,
            steps: Some(20),
            ..RunOptions::default()
        }
        .resolve()
        .unwrap();
        let paper = RunOptions::default().resolve().unwrap();
        let ok = parse_restart("2:4:7").unwrap();
        tolerant.check_restarts(&[ok]).unwrap();
        let msg = |e: Error| e.to_string();
        assert!(msg(paper.check_restarts(&[ok]).unwrap_err()).contains("loss-tolerant"));
        let far = parse_restart("9:4:7").unwrap();
        assert!(msg(tolerant.check_restarts(&[far]).unwrap_err()).contains("4 vehicles"));
        let late = parse_restart("1:4:70").unwrap();
        assert!(msg(tolerant.check_restarts(&[late]).unwrap_err()).contains("last slot"));
        assert!(tolerant.check_restarts(&[ok, ok]).is_err());
        for bad in ["2:7:4", "2:4:4", "2:1:5", "2:4", "x:4:7", "2:-1:7"] {
            assert!(
                msg(parse_restart(bad).unwrap_err()).contains("--restart"),
                "{bad}"
            );
        }
        assert!(tolerant.check_vehicle("--skip", 3).is_ok());
        assert!(msg(tolerant.check_vehicle("--skip", 9).unwrap_err()).contains("`--skip 9`"));
        for bad in ["0", "-1", "nan", "inf"] {
            let mut a = Args::parse(&strings(&["--slot-timeout", bad])).unwrap();
            let e = a.seconds("--slot-timeout", 1.0).unwrap_err();
            assert!(msg(e).contains("--slot-timeout"), "{bad}");
        }
        let mut a = Args::parse(&strings(&["--slot-timeout", "0.5"])).unwrap();
        assert_eq!(
            a.seconds("--slot-timeout", 1.0).unwrap(),
            Duration::from_millis(500)
        );
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(Args::parse(&strings(&["--seed"])).is_err());
        assert!(Args::parse(&strings(&["seed"])).is_err());
        let mut a = Args::parse(&strings(&["--seed", "x"])).unwrap();
        assert!(a.run_options().is_err());
        let mut a = Args::parse(&strings(&["--bogus", "1"])).unwrap();
        a.run_options().unwrap();
        assert!(a.finish().is_err());
        let o = RunOptions {
            loss: Some(2.0),
            ..RunOptions::default()
        };
        assert!(o.resolve().is_err());
        let o = RunOptions {
            config: "no-such-file.toml".into(),
            ..RunOptions::default()
        };
        assert!(o.resolve().is_err());
    }
}
