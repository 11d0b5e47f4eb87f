//! The sans-IO observer `coopnav::Node`: measurements and received frame
//! bytes in, the broadcast frame, the inputs and the events out (as dicts).

use coopnav::frame::{RejectReason, SelfCheckError};
use coopnav::{
    DesyncCause, FaultSource, JoinPrior, Measurement, Node, NodeEvent, SlotInput, SlotOutput,
};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use crate::auth::PyCredentials;
use crate::ccg::PyCcg;
use crate::config::PyFleetConfig;
use crate::convert::{pair, pyf, pyfs, rows, to_points};
use crate::errors::{PyResultExt, invalid};
use crate::measure::PyRangeBearing;

/// A local measurement of one slot (vehicle indices are 0-based). Build one
/// with the static methods:
///
/// * :meth:`range_bearing_to`: range and bearing of ``p^i − p^j`` to vehicle
///   ``other`` (USBL, eqs. 16–18 of the paper);
/// * :meth:`range_bearing_own`: range and bearing of the node's own position
///   (the drone camera to the fire at the origin, eq. 21);
/// * :meth:`position`: the node's own position (GPS, eq. 19);
/// * :meth:`relative_position`: ``p^i − p^j`` (eq. 20).
#[pyclass(module = "ccg_coopnav", name = "Measurement", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyMeasurement {
    inner: Measurement,
}

#[pymethods]
impl PyMeasurement {
    /// Range and bearing of ``p^i − p^j`` to vehicle ``other``.
    #[staticmethod]
    fn range_bearing_to(other: usize, y: &PyRangeBearing) -> Self {
        PyMeasurement {
            inner: Measurement::RangeBearingTo { other, y: y.inner },
        }
    }
    /// Range and bearing of the node's own position.
    #[staticmethod]
    fn range_bearing_own(y: &PyRangeBearing) -> Self {
        PyMeasurement {
            inner: Measurement::RangeBearingOwn { y: y.inner },
        }
    }
    /// The node's own position (GPS), within ``bounds.gps_radius``.
    #[staticmethod]
    fn position(y: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(PyMeasurement {
            inner: Measurement::Position { y: pair(y, "y")? },
        })
    }
    /// The relative position ``p^i − p^j`` of vehicle ``other``, within
    /// ``bounds.relative_radius``.
    #[staticmethod]
    fn relative_position(other: usize, y: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(PyMeasurement {
            inner: Measurement::RelativePosition {
                other,
                y: pair(y, "y")?,
            },
        })
    }
    fn __repr__(&self) -> String {
        match self.inner {
            Measurement::RangeBearingTo { other, y } => format!(
                "Measurement.range_bearing_to({other}, RangeBearing({}, {}))",
                pyf(y.range),
                pyf(y.bearing)
            ),
            Measurement::RangeBearingOwn { y } => format!(
                "Measurement.range_bearing_own(RangeBearing({}, {}))",
                pyf(y.range),
                pyf(y.bearing)
            ),
            Measurement::Position { y } => {
                format!("Measurement.position({})", pyfs(&y))
            }
            Measurement::RelativePosition { other, y } => {
                format!("Measurement.relative_position({other}, {})", pyfs(&y))
            }
        }
    }
}

fn fault_source(s: FaultSource) -> &'static str {
    match s {
        FaultSource::Message => "message",
        FaultSource::RangeBearing => "range_bearing",
        FaultSource::Position => "position",
        FaultSource::Replay => "replay",
    }
}

fn desync_cause(c: DesyncCause) -> &'static str {
    match c {
        DesyncCause::MissedFrame => "missed_frame",
        DesyncCause::DigestMismatch => "digest_mismatch",
        DesyncCause::Joined => "joined",
        DesyncCause::RateLimited => "rate_limited",
    }
}

fn reject_kind(r: &RejectReason) -> &'static str {
    match r {
        RejectReason::Length(_) => "length",
        RejectReason::Header(_) => "header",
        RejectReason::Authentication => "authentication",
        RejectReason::Mode => "mode",
        RejectReason::WrongSender { .. } => "wrong_sender",
        RejectReason::Stale { .. } => "stale",
        RejectReason::Future { .. } => "future",
        RejectReason::Malformed(_) => "malformed",
        RejectReason::OutOfBounds(_) => "out_of_bounds",
        _ => "other",
    }
}

fn withheld_kind(e: &SelfCheckError) -> &'static str {
    match e {
        SelfCheckError::Rejected(_) => "rejected",
        SelfCheckError::Differs(_) => "differs",
        _ => "other",
    }
}

/// One event as a dict: `kind` and the event's fields.
fn event_dict<'py>(py: Python<'py>, e: &NodeEvent) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match e {
        NodeEvent::Broadcast { bytes } => {
            d.set_item("kind", "broadcast")?;
            d.set_item("bytes", bytes)?;
        }
        NodeEvent::Fault {
            k,
            source,
            certified,
        } => {
            d.set_item("kind", "fault")?;
            d.set_item("k", k)?;
            d.set_item("source", fault_source(*source))?;
            d.set_item("certified", certified)?;
        }
        NodeEvent::Reduced { from, to } => {
            d.set_item("kind", "reduced")?;
            d.set_item("from", from)?;
            d.set_item("to", to)?;
        }
        NodeEvent::MessageMissing { k, from } => {
            d.set_item("kind", "message_missing")?;
            d.set_item("k", k)?;
            d.set_item("from", from)?;
        }
        NodeEvent::FrameRejected { k, reason } => {
            d.set_item("kind", "frame_rejected")?;
            d.set_item("k", k)?;
            d.set_item("reason", reject_kind(reason))?;
            d.set_item("message", reason.to_string())?;
        }
        NodeEvent::FrameWithheld { k, reason } => {
            d.set_item("kind", "frame_withheld")?;
            d.set_item("k", k)?;
            d.set_item("reason", withheld_kind(reason))?;
            d.set_item("message", reason.to_string())?;
        }
        NodeEvent::Desynchronized { k, cause } => {
            d.set_item("kind", "desynchronized")?;
            d.set_item("k", k)?;
            d.set_item("cause", desync_cause(*cause))?;
        }
        NodeEvent::Resynchronized { k } => {
            d.set_item("kind", "resynchronized")?;
            d.set_item("k", k)?;
        }
        NodeEvent::Fallback {
            k,
            operation,
            reason,
        } => {
            d.set_item("kind", "fallback")?;
            d.set_item("k", k)?;
            d.set_item("operation", operation)?;
            d.set_item("reason", reason)?;
        }
        NodeEvent::Reacquired { k, vehicle } => {
            d.set_item("kind", "reacquired")?;
            d.set_item("k", k)?;
            d.set_item("vehicle", vehicle)?;
        }
        NodeEvent::Replayed { slots, checkpoint } => {
            d.set_item("kind", "replayed")?;
            d.set_item("slots", slots)?;
            d.set_item("checkpoint", checkpoint)?;
        }
    }
    Ok(d)
}

fn events_list<'py>(py: Python<'py>, events: &[NodeEvent]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for e in events {
        list.append(event_dict(py, e)?)?;
    }
    Ok(list)
}

fn output_dict<'py>(py: Python<'py>, out: &SlotOutput) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "broadcast",
        out.broadcast.as_deref().map(|b| PyBytes::new(py, b)),
    )?;
    d.set_item("inputs", to_points(py, &out.inputs))?;
    d.set_item("events", events_list(py, &out.events)?)?;
    Ok(d)
}

/// The slot input from Python arguments.
fn slot_input(
    k: u64,
    measurements: Option<&Bound<'_, PyAny>>,
    received: Option<&Bound<'_, PyAny>>,
    applied_inputs: Option<&Bound<'_, PyAny>>,
) -> PyResult<SlotInput> {
    let mut input = SlotInput {
        k,
        ..SlotInput::default()
    };
    if let Some(ms) = measurements {
        for m in ms.try_iter()? {
            let m = m?;
            let m = m.cast::<PyMeasurement>().map_err(|_| {
                invalid(format!(
                    "measurements: expected Measurement objects, got {}",
                    m.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })?;
            input.measurements.push(m.get().inner);
        }
    }
    if let Some(frames) = received {
        for f in frames.try_iter()? {
            let f = f?;
            let bytes: Vec<u8> = f
                .extract::<Vec<u8>>()
                .map_err(|_| invalid("received: expected a list of bytes objects"))?;
            input.received.push(bytes);
        }
    }
    if let Some(u) = applied_inputs {
        let rows = rows(u, 2, "applied_inputs")?;
        input.applied_inputs = Some(rows.into_iter().map(|r| [r[0], r[1]]).collect());
    }
    Ok(input)
}

/// One vehicle's synchronized set-based observer (the paper's Algorithms 1
/// and 2): its set ``X_k ⊂ ℝ^{2N}`` of the whole fleet, the synchronized
/// point estimate ``x̂_k`` and the formation inputs.
///
/// The node is sans-IO: once per TDMA slot ``k = 1, 2, …`` it is given what
/// it measured and the frames that arrived (as ``bytes``), and returns what
/// it broadcasts and the inputs. :meth:`step` is :meth:`respond` (everything
/// the slot's output needs) followed by :meth:`settle` (the order
/// reduction, which only the next slot needs); the results are the same
/// bit for bit either way.
///
/// Every output is a dict: ``{"broadcast": bytes | None, "inputs":
/// ndarray (N, 2), "events": [dict, ...]}``; each event has a ``"kind"``
/// (``"broadcast"``, ``"fault"``, ``"reduced"``, ``"message_missing"``,
/// ``"frame_rejected"``, ``"frame_withheld"``, ``"desynchronized"``, ``"resynchronized"``,
/// ``"fallback"``, ``"reacquired"``, ``"replayed"``) and its fields.
///
/// A contract violation (slot out of order, a measurement about an unknown
/// vehicle) raises and leaves the node unchanged; a broken assumption (an
/// empty intersection) is a ``"fault"`` event, and the set stays sound.
#[pyclass(module = "ccg_coopnav", name = "Node")]
#[derive(Debug, Clone)]
pub(crate) struct PyNode {
    inner: Node,
}

#[pymethods]
impl PyNode {
    /// The node of vehicle ``id`` (0-based) at mission start, taking part
    /// in the mission of ``credentials``: it tags its frames with the fleet
    /// key and applies no frame whose tag fails. ``X_0`` is the product of
    /// the boxes ``initial_guess ± initial_radius``.
    #[new]
    fn new(id: usize, config: &PyFleetConfig, credentials: &PyCredentials) -> PyResult<Self> {
        Ok(PyNode {
            inner: Node::new(id, config.inner.clone(), &credentials.inner).py()?,
        })
    }

    /// A node that joins a running fleet (or restarts) after slot ``k``,
    /// from a box ``(centre, radius)`` per vehicle surely containing it and
    /// the input ``own_input`` its own vehicle applies next. Needs the
    /// loss-tolerant mode (:meth:`FleetConfig.loss_tolerant`).
    #[staticmethod]
    fn join(
        id: usize,
        config: &PyFleetConfig,
        credentials: &PyCredentials,
        k: u64,
        boxes: Vec<(Bound<'_, PyAny>, f64)>,
        own_input: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let boxes = boxes
            .iter()
            .map(|(c, r)| Ok((pair(c, "boxes centre")?, *r)))
            .collect::<PyResult<Vec<_>>>()?;
        let prior = JoinPrior {
            k,
            boxes,
            own_input: pair(own_input, "own_input")?,
        };
        Ok(PyNode {
            inner: Node::join(id, config.inner.clone(), &credentials.inner, &prior).py()?,
        })
    }

    /// Runs slot ``k`` (the next one): :meth:`respond` then :meth:`settle`,
    /// with the events of both. ``measurements`` is a list of
    /// :class:`Measurement`, ``received`` the frames (``bytes``) that arrived
    /// in the slot, ``applied_inputs`` (shape ``(N, 2)``) the inputs actually
    /// applied in the previous slot if the vehicle follows another
    /// controller (``None``: the node's own, as in the paper).
    #[pyo3(signature = (k, measurements = None, received = None, applied_inputs = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        k: u64,
        measurements: Option<&Bound<'py, PyAny>>,
        received: Option<&Bound<'py, PyAny>>,
        applied_inputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = slot_input(k, measurements, received, applied_inputs)?;
        let node = &mut self.inner;
        let out = py.detach(|| node.step(input)).py()?;
        output_dict(py, &out)
    }

    /// Runs what slot ``k`` must answer (predict, broadcast or receive,
    /// measure, control) and returns its output; the reduction is left for
    /// :meth:`settle` (a pending one from the last slot runs first).
    #[pyo3(signature = (k, measurements = None, received = None, applied_inputs = None))]
    fn respond<'py>(
        &mut self,
        py: Python<'py>,
        k: u64,
        measurements: Option<&Bound<'py, PyAny>>,
        received: Option<&Bound<'py, PyAny>>,
        applied_inputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = slot_input(k, measurements, received, applied_inputs)?;
        let node = &mut self.inner;
        let out = py.detach(|| node.respond(input)).py()?;
        output_dict(py, &out)
    }

    /// Runs the reduction :meth:`respond` left (if any) and returns its
    /// events (``"reduced"``, or ``"fallback"`` if the certified interval
    /// hull was taken).
    fn settle<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let node = &mut self.inner;
        let events = py.detach(|| node.settle());
        events_list(py, &events)
    }

    /// The vehicle this node runs on (0-based).
    #[getter]
    fn id(&self) -> usize {
        self.inner.id()
    }
    /// The last completed slot.
    #[getter]
    fn slot(&self) -> u64 {
        self.inner.slot()
    }
    /// The fleet configuration.
    #[getter]
    fn config(&self) -> PyFleetConfig {
        PyFleetConfig {
            inner: self.inner.config().clone(),
        }
    }
    /// The fleet set ``X_k ⊂ ℝ^{2N}``.
    #[getter]
    fn fleet_set(&self) -> PyCcg {
        self.inner.fleet_set().clone().into()
    }
    /// This node's set ``C^j X_k`` of vehicle ``j``'s position.
    fn position_set(&self, j: usize) -> PyResult<PyCcg> {
        Ok(self.inner.position_set(j).py()?.into())
    }
    /// The synchronized estimate ``x̂_k``, shape ``(N, 2)``.
    #[getter]
    fn x_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_points(py, self.inner.x_hat())
    }
    /// The inputs ``u_k`` of every vehicle computed in the last slot, shape ``(N, 2)``.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_points(py, self.inner.inputs())
    }
    /// Skipped updates so far: ``{"message", "range_bearing", "position", "replay", "total"}``.
    #[getter]
    fn faults<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.inner.faults();
        let d = PyDict::new(py);
        d.set_item("message", f.message)?;
        d.set_item("range_bearing", f.range_bearing)?;
        d.set_item("position", f.position)?;
        d.set_item("replay", f.replay)?;
        d.set_item("total", f.total())?;
        Ok(d)
    }
    /// Whether the node believes its controller state is the fleet's.
    #[getter]
    fn in_sync(&self) -> bool {
        self.inner.in_sync()
    }
    /// Whether the last slot's reduction still waits for :meth:`settle`.
    #[getter]
    fn has_pending_settle(&self) -> bool {
        self.inner.has_pending_settle()
    }
    /// Loss-tolerant mode: ``(checkpoint slot, logged slots)``; ``None`` in the paper mode.
    #[getter]
    fn replay_window(&self) -> Option<(u64, usize)> {
        self.inner.replay_window()
    }
    /// An independent copy of the node (its set, controller state and
    /// credentials), e.g. to try a slot without committing to it.
    fn copy(&self) -> Self {
        self.clone()
    }
    /// The controller state ``(x̂, u)`` as raw 64-bit words: two nodes are
    /// synchronized exactly when these are equal.
    fn controller_bits(&self) -> Vec<u64> {
        self.inner.controller_bits()
    }

    fn __repr__(&self) -> String {
        format!(
            "Node(id={}, slot={}, n_vehicles={}, variant='{}')",
            self.inner.id(),
            self.inner.slot(),
            self.inner.config().n_vehicles,
            self.inner.config().variant.label()
        )
    }
}
