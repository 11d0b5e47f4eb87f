//! Zenoh's access control for a fleet: which member may publish and
//! subscribe on which of the fleet's keys.
//!
//! Every process of a fleet runs the same access-control list
//! ([`fleet_acl`]), fixed when its session opens. Zenoh applies it to each
//! link by the common name of the certificate at the other end
//! (`cert_common_names`, [`crate::pki::common_name`]): `ingress` rules say
//! what a process accepts from that peer, `egress` rules what it sends to
//! it. Everything not allowed is denied (`default_permission: deny`), so a
//! peer whose certificate names no fleet member (another fleet, a stray
//! certificate of the same authority) can neither publish nor subscribe: its
//! declarations are dropped, nothing is routed to it, and its puts are
//! dropped on arrival.
//!
//! | subject | may publish (`put`, ingress) | may subscribe to (ingress) |
//! |---|---|---|
//! | vehicle `j` | its own `frame/j`, `shadow/*/frame/j`, `peer/j`, `input/j`, `command/j` | its own `sense/j`, `sensor/j`; every `frame/*`, `shadow/*/frame/*`, `peer/*` |
//! | world | `sense/*`, `sensor/*` | `input/*`, `command/*`, `frame/*`, `shadow/*/frame/*`, `peer/*` |
//!
//! Egress mirrors it: a process sends vehicle `j` only frames, pings and
//! `j`'s own slot messages (never another vehicle's measurements or
//! reports), and the world only what it subscribes to. What the list cannot
//! express: on a link it names the *peer*, not the original publisher, and
//! Zenoh peers in this fleet never forward for each other (each pair has
//! its own link); a member that holds a certificate may still send bytes
//! on its own keys that are not authentic, which the tags catch
//! ([`crate::control`], [`coopnav::auth`]).

use serde_json::{Value, json};

use crate::keys;
use crate::pki::{Member, common_name};

fn rule(id: String, flow: &str, message: &str, key_exprs: Vec<String>) -> Value {
    json!({
        "id": id,
        "messages": [message],
        "flows": [flow],
        "permission": "allow",
        "key_exprs": key_exprs,
    })
}

/// What the member `m` of fleet `fleet` may publish (`put`): the keys of its
/// role.
pub fn publishes(fleet: u64, m: Member) -> Vec<String> {
    match m {
        Member::World => vec![keys::senses(fleet), keys::sensors(fleet)],
        Member::Vehicle(j) => vec![
            keys::frame(fleet, j),
            keys::shadow_frame_any(fleet, j),
            keys::peer(fleet, j),
            keys::input(fleet, j),
            keys::command(fleet, j),
        ],
    }
}

/// What the member `m` of fleet `fleet` may subscribe to.
pub fn subscribes(fleet: u64, m: Member) -> Vec<String> {
    let mut k = match m {
        Member::World => vec![keys::inputs(fleet), keys::commands(fleet)],
        Member::Vehicle(j) => vec![keys::sense(fleet, j), keys::sensor(fleet, j)],
    };
    k.extend([
        keys::frames(fleet),
        keys::shadow_frames(fleet),
        keys::peers(fleet),
    ]);
    k
}

/// The subscriptions of the others that the publications of `m` must reach
/// (as they are declared: `coopnav/F/frame/*`, not each vehicle's key).
fn reached(fleet: u64, m: Member) -> Vec<String> {
    match m {
        Member::World => vec![keys::senses(fleet), keys::sensors(fleet)],
        Member::Vehicle(_) => vec![
            keys::inputs(fleet),
            keys::commands(fleet),
            keys::frames(fleet),
            keys::shadow_frames(fleet),
            keys::peers(fleet),
        ],
    }
}

/// The `access_control` section of every process of fleet `fleet` with
/// `n` vehicles (a Zenoh configuration fragment; see the module docs).
pub fn fleet_acl(fleet: u64, n: usize) -> Value {
    let members: Vec<Member> = std::iter::once(Member::World)
        .chain((0..n).map(Member::Vehicle))
        .collect();
    let mut rules = Vec::new();
    let mut subjects = Vec::new();
    let mut policies = Vec::new();
    for &m in &members {
        let name = common_name(fleet, m);
        // What is sent to this member: what it may receive, and the others'
        // subscriptions that its publications must reach.
        let receives: Vec<String> = match m {
            Member::World => subscribes(fleet, m),
            Member::Vehicle(j) => {
                let mut k = vec![keys::sense(fleet, j), keys::sensor(fleet, j)];
                k.extend([
                    keys::frames(fleet),
                    keys::shadow_frames(fleet),
                    keys::peers(fleet),
                ]);
                k
            }
        };
        let ids = [
            format!("{name}/put-in"),
            format!("{name}/sub-in"),
            format!("{name}/put-out"),
            format!("{name}/sub-out"),
        ];
        rules.push(rule(ids[0].clone(), "ingress", "put", publishes(fleet, m)));
        rules.push(rule(
            ids[1].clone(),
            "ingress",
            "declare_subscriber",
            subscribes(fleet, m),
        ));
        rules.push(rule(ids[2].clone(), "egress", "put", receives));
        rules.push(rule(
            ids[3].clone(),
            "egress",
            "declare_subscriber",
            reached(fleet, m),
        ));
        subjects.push(json!({ "id": name, "cert_common_names": [name] }));
        policies.push(json!({ "id": format!("{name}/policy"), "rules": ids, "subjects": [name] }));
    }
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_member_gets_its_own_keys_only() {
        let acl = fleet_acl(3, 2);
        assert_eq!(acl["default_permission"], "deny");
        assert_eq!(acl["subjects"].as_array().unwrap().len(), 3);
        let rule = |id: &str| {
            acl["rules"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["id"] == id)
                .unwrap()["key_exprs"]
                .clone()
        };
        let v1 = "vehicle-1.fleet-3.coopnav";
        assert_eq!(
            rule(&format!("{v1}/put-in")),
            json!([
                "coopnav/3/frame/1",
                "coopnav/3/shadow/*/frame/1",
                "coopnav/3/peer/1",
                "coopnav/3/input/1",
                "coopnav/3/command/1"
            ])
        );
        // Vehicle 1 is sent its own slot messages, never vehicle 0's.
        let out = rule(&format!("{v1}/put-out"));
        assert!(
            out.as_array()
                .unwrap()
                .contains(&json!("coopnav/3/sense/1"))
        );
        assert!(
            !out.as_array()
                .unwrap()
                .contains(&json!("coopnav/3/sense/0"))
        );
        // Nor another vehicle's sensor readings.
        assert!(
            out.as_array()
                .unwrap()
                .contains(&json!("coopnav/3/sensor/1"))
        );
        assert!(
            !out.as_array()
                .unwrap()
                .contains(&json!("coopnav/3/sensor/0"))
        );
        assert_eq!(
            rule("world.fleet-3.coopnav/put-in"),
            json!(["coopnav/3/sense/*", "coopnav/3/sensor/*"])
        );
        // The configuration is one Zenoh accepts.
        let mut c = zenoh::Config::default();
        c.insert_json5("access_control", &acl.to_string()).unwrap();
    }
}
