//! The clocked vehicle loop in process: four nodes on manual clocks, the
//! world's truth and sensors of `scenarios run`, readings and frames that
//! arrive on time, late, early, of the wrong slot or not at all, and clock
//! offsets within and beyond the tolerance. Every set must contain the
//! truth in every slot.

use coopnav::{Node, broadcaster};
use coopnav_sim::{MeasurementModel, NOISE_SALT, Vehicle, draw_measurements};
use rand::SeedableRng;
use rand::rngs::StdRng;

use super::clock::{ManualTime, TimeBase, WallClock};
use super::clocked::{Clocked, ClockedStats, Outbound, QueuedFrames, SlotFrames};
use super::sensing::{LinkDraw, QueuedSensors, RecordedActuators, SensorReading};
use super::{SlotSink, step_slot};
use crate::error::Result;
use crate::wire::VehicleReport;

/// Frames and reports out, kept.
#[derive(Default)]
struct Kept {
    frames: Vec<Vec<u8>>,
    reports: Vec<VehicleReport>,
}
impl SlotSink for Kept {
    fn publish_frame(&mut self, _fleet: usize, frame: Vec<u8>) -> Result<()> {
        self.frames.push(frame);
        Ok(())
    }
    fn answered(&mut self, _k: u64, _crcs: Vec<Option<u32>>) -> Result<()> {
        Ok(())
    }
    fn report(&mut self, report: VehicleReport) -> Result<()> {
        self.reports.push(report);
        Ok(())
    }
}
impl Outbound for Kept {}

type Clock = Clocked<WallClock<ManualTime>, QueuedSensors, RecordedActuators, QueuedFrames, Kept>;

const T0_MS: u64 = 1_000_000;
const MS: i64 = 1000;

/// What a slot's reading of one vehicle does.
#[derive(Clone, Copy, PartialEq)]
enum Arrival {
    /// Arrives 5 ms after the world's slot start.
    OnTime,
    /// Not sent.
    Missing,
    /// Arrives 200 ms after the slot start (after the sensing window).
    Late,
    /// Names the slot before.
    WrongSlot,
    /// The broadcaster's frame arrives after the frame window.
    FrameLate,
    /// The link draw loses the frame.
    FrameLost,
}

/// Runs `steps` slots of four vehicles whose clocks lead the world's by
/// `offsets_ms`, with `arrival(k, i)`; checks containment every slot and
/// returns every vehicle's stats.
fn run(
    steps: u64,
    offsets_ms: [i64; 4],
    arrival: impl Fn(u64, usize) -> Arrival,
) -> Vec<ClockedStats> {
    let run = crate::RunOptions {
        loss_tolerant: true,
        n_max: Some(4),
        steps: Some(steps),
        ..crate::RunOptions::default()
    };
    let resolved = run.resolve().unwrap();
    let (setup, mut truth) = resolved.world().unwrap();
    let config = resolved.fleet_config(0);
    let n = config.n_vehicles;
    assert_eq!(n, 4);
    let dt = config.dt;
    let dt_us = (dt * 1e6) as i64;
    let credentials = coopnav::auth::Credentials::for_simulation(1);
    let mut nodes: Vec<Node> = (0..n)
        .map(|i| Node::new(i, config.clone(), &credentials).unwrap())
        .collect();
    let mut held = setup
        .launch
        .clone()
        .unwrap_or_else(|| nodes[0].inputs().to_vec());
    let model = MeasurementModel::of(&setup);
    let mut truth_rng = StdRng::seed_from_u64(setup.seed);
    let mut noise_rng = StdRng::seed_from_u64(setup.seed ^ NOISE_SALT);
    let t0_us = T0_MS as i64 * MS;
    let mut vehicles: Vec<Clock> = (0..n)
        .map(|i| {
            let time = ManualTime::at(t0_us - 2_000 * MS + offsets_ms[i] * MS);
            let clock = WallClock::new(T0_MS, dt, steps, 50 * MS, time.clone()).unwrap();
            Clocked::new(
                i,
                1,
                setup.launch.clone(),
                clock,
                QueuedSensors::new(time.clone()),
                RecordedActuators::default(),
                SlotFrames::new(config.clone(), &credentials, i, QueuedFrames::new(time)),
                Kept::default(),
            )
        })
        .collect();
    // The world's clock is the true time; vehicle i's reads true + offset.
    let local = |i: usize, true_us: i64| true_us + offsets_ms[i] * MS;
    for k in 1..=steps {
        let s_k = t0_us + (k as i64 - 1) * dt_us;
        // The truth moves with the commands of slot k − 1 (held if none).
        for (i, v) in vehicles.iter().enumerate() {
            if let Some(c) = v.actuators.0.lock().unwrap().iter().find(|c| c.k == k - 1) {
                held[i] = c.u;
            }
        }
        for (v, u) in truth.iter_mut().zip(&held) {
            v.step(*u, dt, &mut truth_rng).unwrap();
        }
        let now: Vec<[f64; 2]> = truth.iter().map(Vehicle::position).collect();
        let s = broadcaster(k, n);
        let measurements = draw_measurements(&now, s, &model, false, &mut noise_rng);
        for (i, v) in vehicles.iter().enumerate() {
            let a = arrival(k, i);
            let reading = SensorReading {
                vehicle: i,
                k: if a == Arrival::WrongSlot { k - 1 } else { k },
                stamp_us: s_k,
                measurements: measurements[i].clone(),
                want_set: false,
                link: (a == Arrival::FrameLost && i != s).then_some(LinkDraw::Lost),
            };
            let at = match a {
                Arrival::Missing => continue,
                Arrival::Late => s_k + 200 * MS,
                _ => s_k + 5 * MS,
            };
            v.sensors.push(local(i, at), reading);
        }
        // The broadcaster first; its frame reaches the others 100 ms into
        // the slot (or after the frame window).
        assert!(step_slot(std::slice::from_mut(&mut nodes[s]), &mut vehicles[s]).unwrap());
        let frame = vehicles[s].out.frames.pop();
        for i in (0..n).filter(|&i| i != s) {
            if let Some(f) = &frame {
                let at = if arrival(k, i) == Arrival::FrameLate {
                    s_k + 300 * MS
                } else {
                    s_k + 100 * MS
                };
                vehicles[i].frames.source().push(local(i, at), s, f.clone());
            }
            assert!(step_slot(std::slice::from_mut(&mut nodes[i]), &mut vehicles[i]).unwrap());
        }
        let state: Vec<f64> = now.iter().flatten().copied().collect();
        for (i, node) in nodes.iter().enumerate() {
            let c = node.fleet_set().contains_point(&state).unwrap();
            assert!(
                matches!(c, ccg_core::Containment::Inside { .. }),
                "slot {k}: vehicle {i}'s set does not contain the truth ({c:?})"
            );
            // The input applied is the one reported.
            let rep = vehicles[i].out.reports.last().unwrap();
            let cmd = *vehicles[i].actuators.0.lock().unwrap().last().unwrap();
            assert_eq!((rep.k, cmd.k, cmd.u), (k, k, rep.input));
        }
    }
    for (i, v) in vehicles.iter_mut().enumerate() {
        // The mission is over: the clock ends it.
        assert!(!step_slot(std::slice::from_mut(&mut nodes[i]), v).unwrap());
    }
    vehicles.iter().map(|v| v.stats).collect()
}

#[test]
fn readings_on_time_are_all_used() {
    let stats = run(6, [0; 4], |_, _| Arrival::OnTime);
    for s in &stats {
        assert_eq!((s.slots, s.readings, s.without_reading), (6, 6, 0));
        assert_eq!((s.frames_missed, s.out_of_window, s.wrong_slot), (0, 0, 0));
    }
}

#[test]
fn missing_late_and_wrong_slot_readings_are_dropped_and_the_sets_stay_sound() {
    let stats = run(8, [0; 4], |k, i| match (k, i) {
        (3, 0) => Arrival::Missing,
        (4, 1) => Arrival::Late,
        (5, 2) => Arrival::WrongSlot,
        (6, 3) => Arrival::FrameLate,
        (7, 1) => Arrival::FrameLost,
        _ => Arrival::OnTime,
    });
    assert_eq!((stats[0].readings, stats[0].without_reading), (7, 1));
    // The late reading is missed in slot 4 and dropped as stale in slot 5.
    assert_eq!((stats[1].readings, stats[1].without_reading), (7, 1));
    assert_eq!(stats[1].wrong_slot, 1);
    assert_eq!((stats[2].readings, stats[2].wrong_slot), (7, 1));
    // Slot 6's broadcaster is vehicle 1 (N = 4): vehicle 3 misses its frame.
    assert_eq!(stats[3].frames_missed, 1);
    assert_eq!(stats[3].readings, 8);
    // Slot 7 (broadcaster 2): vehicle 1's draw loses the frame.
    let lost: Vec<u64> = stats.iter().map(|s| s.frames_lost_by_draw).collect();
    assert_eq!(lost, [0, 1, 0, 0]);
}

#[test]
fn clock_offsets_within_the_tolerance_are_harmless_beyond_it_readings_drop() {
    // Vehicle 1 lags the world by 30 ms, vehicle 2 leads by 30 ms (within
    // τ = 50 ms); vehicle 3 lags by 80 ms: the world's stamps are 80 ms
    // ahead of its clock when they arrive, beyond τ.
    let stats = run(6, [0, -30, 30, -80], |_, _| Arrival::OnTime);
    for s in &stats[..3] {
        assert_eq!((s.readings, s.out_of_window), (6, 0));
    }
    assert_eq!((stats[3].readings, stats[3].out_of_window), (0, 6));
    assert_eq!(stats[3].without_reading, 6);
    // Its frames still arrive (held until their slot when early).
    assert_eq!(stats[3].frames_missed, 0);
}

#[test]
fn a_vehicle_behind_its_clock_runs_the_missed_slots_without_readings() {
    let time = ManualTime::at(T0_MS as i64 * MS + 1_600 * MS);
    let mut clock = WallClock::new(T0_MS, 0.5, 10, 50 * MS, time.clone()).unwrap();
    use super::clock::SlotClock;
    // Slot 2 is long past: yielded at once, its windows over.
    let t = clock.next_slot(2).unwrap().unwrap();
    assert!(t.sense_by_us.unwrap() < time.now_us());
    let mut sensors = QueuedSensors::new(time.clone());
    use super::sensing::SensorSource;
    assert!(sensors.poll(t.sense_by_us).unwrap().is_none());
}
