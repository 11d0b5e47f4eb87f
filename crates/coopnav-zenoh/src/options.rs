//! The run options shared by the world, the vehicles and `launch`, and their
//! command-line form.

use coopnav::sim::{Link, SimSetup};
use coopnav::{FleetConfig, Variant};

use crate::error::{Error, Result};

/// Which paper experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// [`SimSetup::auv_paper`]: 4 AUVs, leader with GPS, USBL.
    Auv,
    /// [`SimSetup::drone_paper`]: 3 drones, camera and relative positions.
    Drone,
}

/// Everything that defines a run. The world and every vehicle must be given
/// the same options: each derives the fleet configuration from them (a real
/// vehicle would have it in its own configuration files), and the frame
/// fingerprint rejects frames of a differently configured node.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The experiment.
    pub scenario: Scenario,
    /// The observer variant.
    pub variant: Variant,
    /// Seed of the world's generators (truth `seed`, noise `seed ^ NOISE_SALT`,
    /// links `seed ^ LINK_SALT`, as in [`coopnav::sim`]).
    pub seed: u64,
    /// Slots to run.
    pub steps: u64,
    /// Independent frame loss probability per receiver and slot.
    pub loss: f64,
    /// Use [`FleetConfig::loss_tolerant`].
    pub loss_tolerant: bool,
    /// Override of `n_max` (smaller is faster).
    pub n_max: Option<usize>,
    /// The fleet id ([`FleetConfig::fleet_id`], part of every key expression).
    pub fleet_id: u64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            scenario: Scenario::Auv,
            variant: Variant::Ccg,
            seed: 1,
            steps: 20,
            loss: 0.0,
            loss_tolerant: false,
            n_max: None,
            fleet_id: 0,
        }
    }
}

impl RunOptions {
    /// The in-process harness setup these options describe (the world's truth,
    /// sensors and link model; the vehicles use only its `config`).
    ///
    /// # Errors
    /// [`Error::Args`] for an invalid configuration.
    pub fn setup(&self) -> Result<SimSetup> {
        let mut setup = match self.scenario {
            Scenario::Auv => SimSetup::auv_paper(self.variant, self.seed),
            Scenario::Drone => SimSetup::drone_paper(self.variant, self.seed),
        };
        if self.loss_tolerant {
            setup = setup.loss_tolerant();
        }
        if let Some(n) = self.n_max {
            setup.config.n_max = n;
        }
        setup.config.fleet_id = self.fleet_id;
        if !(0.0..=1.0).contains(&self.loss) {
            return Err(Error::Args(format!(
                "--loss must be in [0, 1], got {}",
                self.loss
            )));
        }
        if self.loss > 0.0 {
            setup.link = Link::lossy(self.loss);
        }
        setup
            .config
            .validate()
            .map_err(|e| Error::Args(e.to_string()))?;
        Ok(setup)
    }

    /// The fleet configuration.
    ///
    /// # Errors
    /// As [`RunOptions::setup`].
    pub fn config(&self) -> Result<FleetConfig> {
        Ok(self.setup()?.config)
    }

    /// These options as command-line arguments (what `launch` passes on).
    pub fn to_args(&self) -> Vec<String> {
        let mut a = vec![
            "--config".to_string(),
            match self.scenario {
                Scenario::Auv => "auv",
                Scenario::Drone => "drone",
            }
            .to_string(),
            "--variant".into(),
            self.variant.label().into(),
            "--seed".into(),
            self.seed.to_string(),
            "--steps".into(),
            self.steps.to_string(),
            "--loss".into(),
            // `{:?}` of an f64 parses back to the same value.
            format!("{:?}", self.loss),
            "--fleet-id".into(),
            self.fleet_id.to_string(),
        ];
        if self.loss_tolerant {
            a.push("--loss-tolerant".into());
        }
        if let Some(n) = self.n_max {
            a.push("--n-max".into());
            a.push(n.to_string());
        }
        a
    }
}

/// A parsed command line: `--key value` pairs and `--flag`s.
#[derive(Debug, Clone, Default)]
pub struct Args {
    pairs: Vec<(String, Option<String>)>,
    used: Vec<bool>,
}

/// Flags that take no value.
const FLAGS: &[&str] = &["--loss-tolerant", "--realtime", "--quiet", "--join"];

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

    /// The run options (`--config`, `--variant`, `--seed`, `--steps`,
    /// `--loss`, `--loss-tolerant`, `--n-max`, `--fleet-id`).
    ///
    /// # Errors
    /// [`Error::Args`] for an unknown scenario or variant or a value that
    /// does not parse.
    pub fn run_options(&mut self) -> Result<RunOptions> {
        let d = RunOptions::default();
        let scenario = match self.get::<String>("--config")?.as_deref() {
            None | Some("auv") => Scenario::Auv,
            Some("drone") => Scenario::Drone,
            Some(other) => {
                return Err(Error::Args(format!(
                    "unknown --config `{other}` (auv or drone)"
                )));
            }
        };
        let variant = match self.get::<String>("--variant")?.as_deref() {
            None | Some("ccg") => Variant::Ccg,
            Some("cz") => Variant::ConstrainedZonotope,
            Some("noncoop") => Variant::NonCooperative,
            Some(other) => {
                return Err(Error::Args(format!(
                    "unknown --variant `{other}` (ccg, cz or noncoop)"
                )));
            }
        };
        Ok(RunOptions {
            scenario,
            variant,
            seed: self.get("--seed")?.unwrap_or(d.seed),
            steps: self.get("--steps")?.unwrap_or(d.steps),
            loss: self.get("--loss")?.unwrap_or(d.loss),
            loss_tolerant: self.flag("--loss-tolerant"),
            n_max: self.get("--n-max")?,
            fleet_id: self.get("--fleet-id")?.unwrap_or(d.fleet_id),
        })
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
            scenario: Scenario::Drone,
            variant: Variant::ConstrainedZonotope,
            seed: 99,
            steps: 7,
            loss: 0.1 + 0.2,
            loss_tolerant: true,
            n_max: Some(12),
            fleet_id: 5,
        };
        let mut a = Args::parse(&o.to_args()).unwrap();
        assert_eq!(a.run_options().unwrap(), o);
        a.finish().unwrap();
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
            loss: 2.0,
            ..RunOptions::default()
        };
        assert!(o.setup().is_err());
    }
}
