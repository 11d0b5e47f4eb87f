"""One observer step of a 2-node fleet through the sans-IO Node: frames as
bytes, measurements, outputs and events as dicts, and contract errors."""

import numpy as np
import pytest

import ccg_coopnav as cc

TRUTH0 = np.array([[0.0, 0.0], [-5.0, 0.0]])  # p^1 − p^2 = (5, 0): the formation
CREDS = cc.Credentials.for_simulation(1)


def two_node_config():
    cfg = cc.FleetConfig.auv_paper("ccg")
    return cfg.replace(
        n_vehicles=2,
        offsets=[[0.0, 0.0], [5.0, 0.0]],
        initial_guess=[[0.5, -0.5], [-4.5, -0.5]],
        initial_radius=[2.0, 2.0],
        n_max=10,
    )


def first_slot(cfg, nodes):
    """Slot 1: vehicle 0 broadcasts and takes a GPS fix, vehicle 1 receives
    the frame and measures range and bearing to vehicle 0. The truth moves
    with the inputs u_0 both nodes computed (no disturbance)."""
    u0 = nodes[0].inputs
    truth = TRUTH0 + cfg.dt * u0
    out0 = nodes[0].step(1, measurements=[cc.Measurement.position(truth[0])])
    y = cc.RangeBearing.of_position(truth[1] - truth[0])
    out1 = nodes[1].step(
        1, measurements=[cc.Measurement.range_bearing_to(0, y)], received=[out0["broadcast"]]
    )
    return truth, out0, out1


def test_config_round_trips_and_replaces():
    cfg = two_node_config()
    assert (cfg.n_vehicles, cfg.state_dim, cfg.variant, cfg.dt) == (2, 4, "ccg", 0.5)
    assert cc.FleetConfig.from_dict(cfg.to_dict()) == cfg
    assert cfg.broadcast_sides == 6 and cfg.broadcast_bytes > cc.message_bytes(4)
    assert cfg.loss_tolerant() != cfg and cfg.real_time().to_dict()["reduction"]["working_order"] == 10
    assert cc.FleetConfig.drone_paper("cz").variant == "cz"
    windowed = cfg.with_coupling_window(3)
    assert windowed.to_dict()["reduction"]["window"] == 3
    assert windowed.with_coupling_window(None) == cfg
    with pytest.raises(cc.ConfigError, match="reduction.window"):
        cfg.with_coupling_window(0)
    with pytest.raises(cc.ConfigError, match="unknown field `n_maxx`"):
        cfg.replace(n_maxx=3)
    with pytest.raises(cc.ConfigError, match="offsets"):
        cfg.replace(offsets=[[0.0, 0.0]])
    with pytest.raises(cc.ConfigError):
        cc.FleetConfig.from_dict({"variant": "zz"})


def test_one_observer_step_of_a_two_node_fleet():
    cfg = two_node_config()
    nodes = [cc.Node(0, cfg, CREDS), cc.Node(1, cfg, CREDS)]
    assert nodes[0].controller_bits() == nodes[1].controller_bits()
    prior_area = nodes[1].position_set(0).area_bounds(1e-3, 256).outer
    truth, out0, out1 = first_slot(cfg, nodes)

    # The broadcaster's output: its frame, the inputs, a broadcast event.
    assert isinstance(out0["broadcast"], bytes) and len(out0["broadcast"]) == cfg.broadcast_bytes
    assert out0["inputs"].shape == (2, 2)
    assert {"kind": "broadcast", "bytes": cfg.broadcast_bytes} in out0["events"]
    # The receiver applied the frame: no fault, no rejection, no broadcast.
    assert out1["broadcast"] is None
    kinds = {e["kind"] for e in out1["events"]}
    assert not kinds & {"fault", "frame_rejected", "message_missing", "desynchronized"}, out1
    for node in nodes:
        assert node.slot == 1 and node.in_sync and node.faults["total"] == 0
        # Sound: the truth is in the fleet set of both nodes.
        assert not node.fleet_set.contains_point(truth.ravel()).is_outside
        assert node.fleet_set.dim == 4 and node.x_hat.shape == (2, 2)
    # The GPS fix shrank vehicle 0's own set to about the 0.1 m disc.
    own = nodes[0].position_set(0).area_bounds(1e-3, 256)
    assert own.outer < 0.05 < prior_area
    # Both nodes computed the same inputs (the paper's lossless mode).
    assert nodes[0].controller_bits() == nodes[1].controller_bits()
    np.testing.assert_array_equal(out0["inputs"], out1["inputs"])


def test_respond_then_settle_is_step():
    cfg = two_node_config()
    a = [cc.Node(0, cfg, CREDS), cc.Node(1, cfg, CREDS)]
    b = [node.copy() for node in a]
    _, out_a0, out_a1 = first_slot(cfg, a)
    u0 = b[0].inputs
    truth = TRUTH0 + cfg.dt * u0
    r0 = b[0].respond(1, measurements=[cc.Measurement.position(truth[0])])
    assert r0["broadcast"] == out_a0["broadcast"]
    events = b[0].settle()
    assert isinstance(events, list) and not b[0].has_pending_settle
    y = cc.RangeBearing.of_position(truth[1] - truth[0])
    r1 = b[1].respond(1, [cc.Measurement.range_bearing_to(0, y)], [r0["broadcast"]])
    b[1].settle()
    np.testing.assert_array_equal(r1["inputs"], out_a1["inputs"])
    assert b[1].fleet_set == a[1].fleet_set


def rejections(events):
    return [e["reason"] for e in events if e["kind"] == "frame_rejected"]


def test_frames_are_authenticated_before_use():
    cfg = two_node_config()
    sender = cc.Node(0, cfg, CREDS)
    out = sender.step(1, measurements=[cc.Measurement.position([0.0, 0.0])])
    frame = out["broadcast"]
    damaged = bytearray(frame)
    damaged[20] ^= 0xFF
    res = cc.Node(1, cfg, CREDS).step(1, received=[bytes(damaged)])
    assert rejections(res["events"]) == ["authentication"]
    rejected = [e for e in res["events"] if e["kind"] == "frame_rejected"][0]
    assert rejected["k"] == 1 and "tag does not verify" in rejected["message"]
    assert any(e["kind"] == "message_missing" and e["from"] == 0 for e in res["events"])
    # Another mission, another fleet key, another configuration: no frame verifies.
    other_mission = cc.Credentials(CREDS.key, cc.MissionId.for_simulation(2))
    other_key = cc.Credentials(cc.FleetKey.for_simulation(2), CREDS.mission)
    for node in (
        cc.Node(1, cfg, other_mission),
        cc.Node(1, cfg, other_key),
        cc.Node(1, cfg.replace(fleet_id=7), CREDS),
    ):
        assert rejections(node.step(1, received=[frame])["events"]) == ["authentication"]
    # Truncated or padded frames are refused on their length.
    assert rejections(cc.Node(1, cfg, CREDS).step(1, received=[frame[:10]])["events"]) == ["length"]
    # The genuine frame replayed later: in slot 2 it is not the slot's
    # broadcaster's (vehicle 1 sends then), in slot 3 it is stale.
    late = cc.Node(1, cfg, CREDS)
    late.step(1, received=[frame])
    assert rejections(late.step(2, received=[frame])["events"]) == ["wrong_sender"]
    assert rejections(late.step(3, received=[frame])["events"]) == ["stale"]


def test_credentials():
    key = cc.FleetKey.from_bytes(bytes(range(32)))
    assert cc.FleetKey.from_hex(key.to_hex()) == key and len(key.to_hex()) == 64
    assert "redacted" in repr(key) and key.to_hex() not in repr(cc.Credentials(key, CREDS.mission))
    m = cc.MissionId.from_hex("00" * 15 + "ff")
    assert m.to_hex() == "00" * 15 + "ff" and cc.MissionId.from_bytes(bytes(15) + b"\xff") == m
    assert hash(m) == hash(cc.MissionId.from_hex(m.to_hex()))
    assert cc.Credentials.for_simulation(1) == CREDS != cc.Credentials.for_simulation(2)
    assert CREDS.key == cc.FleetKey.for_simulation(1)
    with pytest.raises(cc.InvalidArgumentError, match="needs 32 bytes"):
        cc.FleetKey.from_bytes(b"short")
    with pytest.raises(cc.InvalidArgumentError, match="64 hexadecimal digits"):
        cc.FleetKey.from_hex("abc")
    with pytest.raises(cc.InvalidArgumentError, match="32 hexadecimal digits"):
        cc.MissionId.from_hex("zz" * 16)


def test_contract_errors_leave_the_node_unchanged():
    cfg = two_node_config()
    node = cc.Node(1, cfg, CREDS)
    before = node.fleet_set
    with pytest.raises(cc.SlotOrderError, match="expected k = 1, got 2"):
        node.step(2)
    with pytest.raises(cc.NodeInputError, match="to oneself"):
        node.step(1, [cc.Measurement.relative_position(1, [1.0, 0.0])])
    with pytest.raises(cc.NodeInputError, match="does not exist"):
        node.step(1, [cc.Measurement.range_bearing_to(5, cc.RangeBearing(1.0, 0.0))])
    with pytest.raises(cc.NodeInputError, match="NaN"):
        node.step(1, [cc.Measurement.position([float("nan"), 0.0])])
    with pytest.raises(cc.NodeInputError, match="applied inputs"):
        node.step(1, applied_inputs=np.zeros((3, 2)))
    with pytest.raises(cc.InvalidArgumentError, match="Measurement objects"):
        node.step(1, measurements=["gps"])
    assert node.slot == 0 and node.fleet_set == before
    with pytest.raises(cc.ConfigError, match="does not exist in a fleet of 2"):
        cc.Node(2, cfg, CREDS)
    with pytest.raises(cc.NodeInputError):
        node.position_set(2)


def test_join_needs_the_loss_tolerant_mode():
    cfg = two_node_config()
    boxes = [([0.0, 0.0], 1.0), ([-5.0, 0.0], 1.0)]
    with pytest.raises(cc.ConfigError, match="loss-tolerant"):
        cc.Node.join(1, cfg, CREDS, 10, boxes, [0.0, 0.0])
    node = cc.Node.join(1, cfg.loss_tolerant(), CREDS, 10, boxes, [0.0, 0.0])
    assert node.slot == 10 and not node.in_sync and node.replay_window == (10, 0)


def test_compact_frames():
    cfg = two_node_config()
    compact = cfg.replace(precision="compact")
    assert compact.to_dict()["precision"] == "compact"
    nodes = [cc.Node(0, compact, CREDS), cc.Node(1, compact, CREDS)]
    truth, out0, out1 = first_slot(compact, nodes)
    assert len(out0["broadcast"]) < cfg.broadcast_bytes
    kinds = {e["kind"] for e in out1["events"]}
    assert not kinds & {"fault", "frame_rejected", "message_missing"}, out1
    assert not nodes[1].fleet_set.contains_point(truth.ravel()).is_outside
