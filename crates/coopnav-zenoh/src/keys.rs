//! Key expressions: one per fleet, kind of message and vehicle.
//!
//! | key | direction | payload |
//! |---|---|---|
//! | `coopnav/<fleet_id>/frame/<vehicle>` | vehicle → every vehicle | the node's broadcast frame ([`coopnav::frame`]) |
//! | `coopnav/<fleet_id>/peer/<vehicle>` | vehicle → every vehicle | presence ping (its incarnation id), every 100 ms |
//! | `coopnav/<fleet_id>/sense/<vehicle>` | world → vehicle | [`crate::wire::ToVehicle`]: slot tick, measurements, the link's verdict on the slot's frame |
//! | `coopnav/<fleet_id>/input/<vehicle>` | vehicle → world | [`crate::wire::ToWorld`]: hello, peers heard, then per slot the applied input and status |
//!
//! A fleet only subscribes below its own `coopnav/<fleet_id>/`: a second
//! fleet on the same Zenoh network with another id never reaches it. A frame
//! published on this fleet's frame keys by something of another fleet or
//! configuration is handed to the node, which rejects it
//! ([`coopnav::frame::RejectReason::OtherFleet`]).

/// `coopnav/<fleet>/frame/<vehicle>`.
pub fn frame(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/frame/{vehicle}")
}

/// `coopnav/<fleet>/frame/*`: every vehicle's frames.
pub fn frames(fleet: u64) -> String {
    format!("coopnav/{fleet}/frame/*")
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

/// `coopnav/<fleet>/input/<vehicle>`.
pub fn input(fleet: u64, vehicle: usize) -> String {
    format!("coopnav/{fleet}/input/{vehicle}")
}

/// `coopnav/<fleet>/input/*`: every vehicle's reports.
pub fn inputs(fleet: u64) -> String {
    format!("coopnav/{fleet}/input/*")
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
    }
}
