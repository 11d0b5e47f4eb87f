//! Building a node: at mission start ([`Node::new`]) or joining a running
//! fleet from a prior ([`Node::join`]).

use ccg_core::Ccg;
use ccg_reduce::nd::NdReduceOptions;

use super::replay::Tolerant;
use super::{FaultCounts, JoinPrior, Node};
use crate::auth::{Credentials, FrameAuth};
use crate::config::{FleetConfig, SyncMode};
use crate::directions::fleet_directions;
use crate::error::{NodeError, Result};
use crate::formation::formation_inputs;
use crate::frame::ControlGrid;
use crate::tolerant::{InputBook, ReplayLog};

impl Node {
    /// A node for vehicle `id` (0-based) with the fleet-wide `config`, taking
    /// part in the mission of `credentials` ([`crate::auth`]): it tags its
    /// frames with the fleet key and applies no frame whose tag fails.
    /// `X_0` is the product of the boxes `initial_guess ± initial_radius`.
    ///
    /// # Errors
    /// [`NodeError::Config`] for an invalid configuration or `id ≥ N`.
    pub fn new(id: usize, config: FleetConfig, credentials: &Credentials) -> Result<Node> {
        config.validate()?;
        let n = config.n_vehicles;
        if id >= n {
            return Err(NodeError::Config {
                field: "id",
                reason: format!("vehicle {id} does not exist in a fleet of {n}"),
            });
        }
        let mut lo = Vec::with_capacity(2 * n);
        let mut hi = Vec::with_capacity(2 * n);
        for (g, r) in config.initial_guess.iter().zip(&config.initial_radius) {
            for a in 0..2 {
                lo.push(g[a] - r);
                hi.push(g[a] + r);
            }
        }
        let set = Ccg::interval(&lo, &hi)?;
        let mut x_hat = config.initial_guess.clone();
        let zero = vec![[0.0; 2]; n];
        let mut inputs = formation_inputs(&config, 0, &x_hat, &zero);
        let tolerant = match config.sync {
            SyncMode::Lossless => None,
            SyncMode::LossTolerant { input_history } => {
                let grid = ControlGrid::of(&config);
                grid.round_positions(&mut x_hat, None);
                inputs = formation_inputs(&config, 0, &x_hat, &zero);
                grid.round_inputs(&mut inputs);
                let mut book = InputBook::new(
                    n,
                    config.max_speed,
                    config.max_speed_change,
                    grid.input_grain(),
                );
                // Every node starts from the same configuration: u_0 is common knowledge.
                for (j, u) in inputs.iter().enumerate() {
                    book.confirm(j, 0, *u);
                }
                Some(Tolerant {
                    book,
                    log: ReplayLog::new(0, set.clone()),
                    history: input_history,
                })
            }
        };
        let reduce_options = NdReduceOptions {
            // Per-vehicle and pairwise-relative template directions, 4 each (used with
            // both signs): the measured recommendation of `ccg_reduce::nd`.
            template_directions: fleet_directions(n, 4, 4),
            combined_template_fraction: config.reduction.template_fraction,
            threads: config.reduction.threads,
            ..NdReduceOptions::default()
        };
        Ok(Node {
            id,
            auth: FrameAuth::new(credentials, &config),
            config,
            set,
            x_hat,
            inputs,
            k: 0,
            faults: FaultCounts::default(),
            reduce_options,
            in_sync: true,
            authoritative: true,
            joined_at: 0,
            tolerant,
            fault_streak: vec![0; n],
            failed_updates: Vec::new(),
            pending: None,
        })
    }

    /// A node that joins a running fleet, or restarts after a crash, from a
    /// prior box around every vehicle. Only the loss-tolerant mode can do
    /// this soundly: the node knows no other vehicle's inputs, so it predicts
    /// them with the limiter's intervals until their frames confirm them, and
    /// its controller state is not adopted by others until it has adopted a
    /// frame itself (or heard none for a full TDMA round).
    ///
    /// # Errors
    /// [`NodeError::Config`] for an invalid configuration, `id ≥ N` or the
    /// paper mode; [`NodeError::Input`] for a prior of the wrong size or with
    /// non-finite or negative values.
    pub fn join(
        id: usize,
        config: FleetConfig,
        credentials: &Credentials,
        prior: &JoinPrior,
    ) -> Result<Node> {
        let mut node = Node::new(id, config, credentials)?;
        let n = node.config.n_vehicles;
        let SyncMode::LossTolerant { input_history } = node.config.sync else {
            return Err(NodeError::Config {
                field: "sync",
                reason: "joining mid-mission needs the loss-tolerant mode".into(),
            });
        };
        let finite = prior
            .boxes
            .iter()
            .all(|(c, r)| c.iter().all(|v| v.is_finite()) && r.is_finite() && *r >= 0.0)
            && prior.own_input.iter().all(|v| v.is_finite());
        if prior.boxes.len() != n || !finite {
            return Err(NodeError::Input(format!(
                "a join prior needs {n} finite boxes with non-negative radii and a finite input"
            )));
        }
        let mut lo = Vec::with_capacity(2 * n);
        let mut hi = Vec::with_capacity(2 * n);
        for (c, r) in &prior.boxes {
            for a in 0..2 {
                lo.push((c[a] - r).next_down());
                hi.push((c[a] + r).next_up());
            }
        }
        node.set = Ccg::interval(&lo, &hi)?;
        node.x_hat = prior.boxes.iter().map(|(c, _)| *c).collect();
        let grid = ControlGrid::of(&node.config);
        grid.round_positions(&mut node.x_hat, None);
        let mut inputs = vec![[0.0; 2]; n];
        inputs[id] = prior.own_input;
        node.inputs = inputs;
        node.k = prior.k;
        node.joined_at = prior.k;
        node.in_sync = false;
        node.authoritative = false;
        let mut book = InputBook::new(
            n,
            node.config.max_speed,
            node.config.max_speed_change,
            grid.input_grain(),
        );
        book.confirm(id, prior.k, prior.own_input);
        node.tolerant = Some(Tolerant {
            book,
            log: ReplayLog::new(prior.k, node.set.clone()),
            history: input_history,
        });
        Ok(node)
    }
}
