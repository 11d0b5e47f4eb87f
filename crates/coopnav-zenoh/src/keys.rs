//! Key expressions: one per fleet, kind of message and vehicle.
//!
//! | key | direction | payload |
//! |---|---|---|
//! | `coopnav/<fleet_id>/frame/<vehicle>` | vehicle → every vehicle | the driving observer's node's broadcast frame ([`coopnav::frame`]) |
//! | `coopnav/<fleet_id>/shadow/<f>/frame/<vehicle>` | vehicle → every vehicle | the frame of its node of shadow fleet `f ≥ 1` (the run's observer `f`) |
//! | `coopnav/<fleet_id>/peer/<vehicle>` | vehicle → every vehicle | presence ping (its incarnation id), every 100 ms |
//! | `coopnav/<fleet_id>/sense/<vehicle>` | world → vehicle | [`crate::wire::ToVehicle`]: slot tick, measurements, the link's verdict on the slot's frame |
//! | `coopnav/<fleet_id>/input/<vehicle>` | vehicle → world | [`crate::wire::ToWorld`]: hello, peers heard, then per slot the applied input and status |
//! | `coopnav/<fleet_id>/sensor/<vehicle>` | sensors (the simulated world) → vehicle | [`crate::vehicle::sensing::SensorReading`]: a clocked vehicle's measurements of a slot |
//! | `coopnav/<fleet_id>/command/<vehicle>` | vehicle → actuators (the simulated world) | [`crate::vehicle::sensing::ActuatorCommand`]: the input a clocked vehicle applies |
//!
//! A fleet only subscribes below its own `coopnav/<fleet_id>/`, and Zenoh's
//! access control ([`crate::acl`]) lets each member publish only on the
//! keys of its role and subscribe only to what it needs. A frame that
//! reaches a node anyway and is not of this fleet, mission and
//! configuration is rejected by the node (its tag does not verify).
//!
//! Every observer of a run (the driving one and each shadow) is a fleet of
//! its own with its own frame keys, so fleets never mix frames; the presence,
//! sense and input keys are the vehicle's, shared by its nodes.

/// `coopnav/<fleet>/frame/<vehicle>`.
pub fn frame(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/frame/{vehicle}")
}

/// `coopnav/<fleet>/frame/*`: every vehicle's frames.
pub fn frames(fleet: u64) -> String {
    format!("coopnav/{fleet}/frame/*")
}

/// The frame key of `vehicle` in observer fleet `f` of the run: 0 the
/// driving fleet ([`frame`]), `f ≥ 1` `coopnav/<fleet>/shadow/<f>/frame/<vehicle>`.
pub fn observer_frame(fleet: u64, f: usize, vehicle: usize) -> String {
    match f {
        0 => frame(fleet, vehicle),
        f => format!("coopnav/{fleet}/shadow/{f}/frame/{vehicle}"),
    }
}

/// Every vehicle's frames of observer fleet `f` ([`observer_frame`]).
pub fn observer_frames(fleet: u64, f: usize) -> String {
    match f {
        0 => frames(fleet),
        f => format!("coopnav/{fleet}/shadow/{f}/frame/*"),
    }
}

/// `coopnav/<fleet>/shadow/*/frame/*`: every shadow fleet's frames.
pub fn shadow_frames(fleet: u64) -> String {
    format!("coopnav/{fleet}/shadow/*/frame/*")
}

/// `coopnav/<fleet>/peer/<vehicle>`.
pub fn peer(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/peer/{vehicle}")
}

/// `coopnav/<fleet>/peer/*`: every vehicle's presence pings.
pub fn peers(fleet: u64) -> String {
    format!("coopnav/{fleet}/peer/*")
}

/// `coopnav/<fleet>/sense/<vehicle>`.
pub fn sense(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/sense/{vehicle}")
}

/// `coopnav/<fleet>/sense/*`: every vehicle's slot messages (what the world
/// publishes).
pub fn senses(fleet: u64) -> String {
    format!("coopnav/{fleet}/sense/*")
}

/// `coopnav/<fleet>/shadow/*/frame/<vehicle>`: the vehicle's frames of every
/// shadow fleet.
pub fn shadow_frame_any(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/shadow/*/frame/{vehicle}")
}

/// `coopnav/<fleet>/input/<vehicle>`.
pub fn input(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/input/{vehicle}")
}

/// `coopnav/<fleet>/input/*`: every vehicle's reports.
pub fn inputs(fleet: u64) -> String {
    format!("coopnav/{fleet}/input/*")
}

/// `coopnav/<fleet>/sensor/<vehicle>`: a clocked vehicle's readings.
pub fn sensor(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/sensor/{vehicle}")
}

/// `coopnav/<fleet>/sensor/*`: every vehicle's readings.
pub fn sensors(fleet: u64) -> String {
    format!("coopnav/{fleet}/sensor/*")
}

/// `coopnav/<fleet>/command/<vehicle>`: a clocked vehicle's inputs.
pub fn command(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/command/{vehicle}")
}

/// `coopnav/<fleet>/command/*`: every vehicle's inputs.
pub fn commands(fleet: u64) -> String {
    format!("coopnav/{fleet}/command/*")
}

/// The vehicle index at the end of a key (`…/<vehicle>`), if there is one.
pub fn vehicle_of(key: &str) -> Option<usize> {
    key.rsplit('/').next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip_the_vehicle() {
        assert_eq!(frame(7, 3), "coopnav/7/frame/3");
        assert_eq!(vehicle_of(&frame(7, 3)), Some(3));
        assert_eq!(vehicle_of("coopnav/7/frame/x"), None);
        assert_eq!(observer_frame(7, 0, 3), frame(7, 3));
        assert_eq!(observer_frame(7, 2, 3), "coopnav/7/shadow/2/frame/3");
        assert_eq!(vehicle_of(&observer_frame(7, 2, 3)), Some(3));
        assert_eq!(observer_frames(7, 1), "coopnav/7/shadow/1/frame/*");
    }
}
