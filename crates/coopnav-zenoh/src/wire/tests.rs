//! Round trips and malformed input of the world ↔ vehicle messages.

use ccg_core::measure::RangeBearing;

use super::codec::W;
use super::*;

#[test]
fn messages_round_trip_bit_for_bit() {
    let tick = ToVehicle::Slot(SlotMsg {
        k: 9,
        measurements: vec![
            Measurement::RangeBearingTo {
                other: 2,
                y: RangeBearing {
                    range: 0.1 + 0.2,
                    bearing: -1.0e-300,
                },
            },
            Measurement::Position {
                y: [f64::MIN_POSITIVE, -0.0],
            },
            Measurement::RelativePosition {
                other: 1,
                y: [1.0, 2.0],
            },
            Measurement::RangeBearingOwn {
                y: RangeBearing {
                    range: 3.0,
                    bearing: 0.5,
                },
            },
        ],
        frame: Some(FrameVerdict {
            sender: 2,
            crc: 0xFEED_F00D,
            delivery: Delivery::Corrupted(usize::MAX, 0x81),
        }),
        want_set: true,
        shadows: vec![
            None,
            Some(FrameVerdict {
                sender: 2,
                crc: 0x0BAD_CAFE,
                delivery: Delivery::Lost,
            }),
        ],
        applied: vec![[0.5, -0.0], [1.0e-12, 3.0]],
    });
    let b = tick.encode();
    assert_eq!(ToVehicle::decode(&b).ok(), Some(tick));
    for delivery in [Delivery::OnTime, Delivery::Lost, Delivery::Late] {
        let t = ToVehicle::Slot(SlotMsg {
            k: 2,
            frame: Some(FrameVerdict {
                sender: 0,
                crc: 1,
                delivery,
            }),
            ..SlotMsg::default()
        });
        assert_eq!(ToVehicle::decode(&t.encode()).ok(), Some(t));
    }
    let join = ToVehicle::Join(JoinPrior {
        k: 6,
        boxes: vec![([1.0, -2.0], 0.5), ([3.0, 4.0], 100.0)],
        own_input: [0.3, -0.0],
    });
    assert_eq!(ToVehicle::decode(&join.encode()).ok(), Some(join));
    let rep = ToWorld::Report(Box::new(VehicleReport {
        k: 3,
        vehicle: 1,
        fleet: 2,
        input: [0.25, -0.125],
        x_hat: vec![[1.0, 2.0]; 4],
        inputs: vec![[0.1, 0.3]; 4],
        in_sync: true,
        order: 7,
        n_generators: 56,
        n_constraints: 12,
        frame_crc: Some(0xDEAD_BEEF),
        events: EventCounts {
            missing: 1,
            broadcast_bytes: 192,
            ..EventCounts::default()
        },
        faults: vec![FaultNote {
            k: 3,
            source: 1,
            certified: true,
        }],
        heard: vec![(0, 17), (2, 99)],
        step_micros: 1234,
        settle_micros: 99,
        set_json: Some(b"{}".to_vec()),
    }));
    assert_eq!(ToWorld::decode(&rep.encode()).ok(), Some(rep));
    let hello = ToWorld::Hello {
        vehicle: 3,
        fingerprints: vec![0xDEAD_BEEF_0123_4567, 1],
        incarnation: 7,
        heard: vec![(1, 5)],
    };
    assert_eq!(ToWorld::decode(&hello.encode()).ok(), Some(hello));
    let heard = ToWorld::Heard {
        vehicle: 1,
        heard: vec![(0, 5), (3, 6)],
    };
    assert_eq!(ToWorld::decode(&heard.encode()).ok(), Some(heard));
    for frame_crc in [None, Some(0xABCD_0123)] {
        let answered = ToWorld::Answered {
            k: 41,
            vehicle: 3,
            frame_crc,
            shadow_crcs: vec![frame_crc, None],
        };
        assert_eq!(ToWorld::decode(&answered.encode()).ok(), Some(answered));
    }
    let bye = ToWorld::Bye {
        vehicle: 2,
        slots: 8,
        cpu_ms: 120,
        max_rss_kib: 4096,
        control_rejected: 3,
    };
    assert_eq!(ToWorld::decode(&bye.encode()).ok(), Some(bye));
    for msg in [
        ToVehicle::End,
        ToVehicle::Refused {
            fingerprints: vec![u64::MAX - 5],
        },
        ToVehicle::Declined {
            reason: "the paper mode: Node::join needs the loss-tolerant one".into(),
        },
        ToVehicle::Rejoin(JoinPrior {
            k: 9,
            boxes: vec![([0.0, 1.0], 1.0), ([-3.0, 2.5], 100.0)],
            own_input: [-0.5, 0.25],
        }),
    ] {
        assert_eq!(ToVehicle::decode(&msg.encode()).ok(), Some(msg));
    }
}

#[test]
fn garbage_is_an_error_not_a_panic() {
    let good = ToVehicle::Slot(SlotMsg {
        k: 1,
        frame: Some(FrameVerdict {
            sender: 1,
            crc: 7,
            delivery: Delivery::Late,
        }),
        ..SlotMsg::default()
    })
    .encode();
    for cut in 0..good.len() {
        assert!(ToVehicle::decode(&good[..cut]).is_err());
        assert!(ToWorld::decode(&good[..cut]).is_err());
    }
    let mut long = good.clone();
    long.push(0);
    assert!(ToVehicle::decode(&long).is_err());
    // A length field claiming more than is there.
    let mut huge = W::new(TAG_SLOT);
    huge.u64(1);
    huge.u8(0);
    huge.u32(u32::MAX);
    assert!(ToVehicle::decode(&huge.0).is_err());
    let mut hello = W::new(TAG_HELLO);
    hello.u8(0);
    hello.u32(0);
    hello.u32(0);
    hello.u32(u32::MAX);
    assert!(ToWorld::decode(&hello.0).is_err());
}
