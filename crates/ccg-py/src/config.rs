//! `FleetConfig`: the parameters shared by every node of a fleet, as a
//! Python object that converts to and from a dict (the serde layout of
//! `coopnav::FleetConfig`).

use coopnav::{FleetConfig, Variant};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::errors::{PyResultExt, config as config_err, invalid};

/// A variant by name, as [`Variant`]'s `FromStr` reads it (`"ccg"`, `"cz"`,
/// `"noncoop"` or the long names).
pub(crate) fn variant(name: &str) -> PyResult<Variant> {
    name.parse::<Variant>().map_err(|e| invalid(e.to_string()))
}

/// Parameters shared by every node of a fleet (identical on all nodes, or
/// their frames are rejected as another fleet's).
///
/// Build one with :meth:`auv_paper` or :meth:`drone_paper` (the two
/// experiments of the paper) and change fields with :meth:`replace`, or
/// from a dict with :meth:`from_dict` (missing fields take the AUV fleet's
/// values; unknown fields are a :class:`ConfigError`). :meth:`to_dict`
/// shows every field: ``n_vehicles``, ``dt``, ``n_max``, ``n_transmit``,
/// ``gain``, ``centroid_gain``, ``offsets``, ``max_speed``,
/// ``max_speed_change``, ``reference``, ``bounds``, ``variant`` (``"ccg"``,
/// ``"cz"`` or ``"noncoop"``), ``precision`` (``"f64"``/``"f32"``),
/// ``initial_guess``, ``initial_radius``, ``sync``, ``fleet_id``,
/// ``recovery``, ``reduction`` and ``polygon``. Angles are in radians.
#[pyclass(module = "ccg_coopnav", name = "FleetConfig", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PyFleetConfig {
    pub(crate) inner: FleetConfig,
}

fn checked(inner: FleetConfig) -> PyResult<PyFleetConfig> {
    inner.validate().py()?;
    Ok(PyFleetConfig { inner })
}

#[pymethods]
impl PyFleetConfig {
    /// The AUV fleet of the paper's Sec. 3.1 (N = 4, ``n_max = 100``,
    /// ``n_transmit = 4``, range ±0.01 m, bearing ±10°, GPS radius 0.1 m).
    #[staticmethod]
    #[pyo3(signature = (variant = "ccg"))]
    fn auv_paper(variant: &str) -> PyResult<Self> {
        checked(FleetConfig::auv_paper(self::variant(variant)?))
    }

    /// The drone fleet of the paper's Sec. 3.2 (N = 3, ``n_max = 20``,
    /// bearing ±30°, relative positions, the fire at the origin).
    #[staticmethod]
    #[pyo3(signature = (variant = "ccg"))]
    fn drone_paper(variant: &str) -> PyResult<Self> {
        checked(FleetConfig::drone_paper(self::variant(variant)?))
    }

    /// A configuration from a dict of fields (see the class docs); missing
    /// fields take the AUV fleet's values. Validated.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let inner: FleetConfig = pythonize::depythonize(d.as_any())
            .map_err(|e| config_err(format!("FleetConfig: {e}")))?;
        checked(inner)
    }

    /// Every field as a dict (nested dicts and lists of floats).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.inner).map_err(|e| config_err(e.to_string()))
    }

    /// A copy with the given fields changed (``cfg.replace(n_max=20)``);
    /// nested fields are replaced whole. Validated.
    #[pyo3(signature = (**changes))]
    fn replace(&self, py: Python<'_>, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let d = self.to_dict(py)?.cast_into::<PyDict>()?;
        if let Some(changes) = changes {
            for (k, v) in changes.iter() {
                let key: String = k.extract()?;
                if !d.contains(&key)? {
                    return Err(config_err(format!("FleetConfig: unknown field `{key}`")));
                }
                d.set_item(key, v)?;
            }
        }
        Self::from_dict(&d)
    }

    /// This configuration in the loss-tolerant mode (sound under any frame
    /// loss; input history ``2N − 1``, a default rate limit if none).
    fn loss_tolerant(&self) -> PyResult<Self> {
        checked(self.inner.clone().loss_tolerant())
    }

    /// The measured real-time settings: working order ``min(n_max, 15)``,
    /// template share 0.5, a lighter broadcast polygon.
    fn real_time(&self) -> PyResult<Self> {
        checked(self.inner.clone().real_time())
    }

    /// This configuration working at order ``order`` (``≤ n_max``).
    fn with_working_order(&self, order: usize) -> PyResult<Self> {
        checked(self.inner.clone().with_working_order(order))
    }

    /// This configuration with the coupling window ``window``: at a
    /// reduction a node keeps coupled only itself and the last ``window``
    /// broadcasters (``None``: the whole fleet, as in the paper).
    #[pyo3(signature = (window))]
    fn with_coupling_window(&self, window: Option<usize>) -> PyResult<Self> {
        checked(self.inner.clone().with_coupling_window(window))
    }

    /// Number of vehicles ``N``.
    #[getter]
    fn n_vehicles(&self) -> usize {
        self.inner.n_vehicles
    }
    /// Slot length ``Δt`` in seconds.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }
    /// Dimension ``2N`` of the fleet state.
    #[getter]
    fn state_dim(&self) -> usize {
        self.inner.state_dim()
    }
    /// The observer variant: ``"ccg"``, ``"cz"`` or ``"noncoop"``.
    #[getter]
    fn variant(&self) -> &'static str {
        self.inner.variant.label()
    }
    /// Sides ``2 n_transmit − 2`` of the broadcast polygon.
    #[getter]
    fn broadcast_sides(&self) -> usize {
        self.inner.broadcast_sides()
    }
    /// Bytes of one broadcast frame of this configuration.
    #[getter]
    fn broadcast_bytes(&self) -> usize {
        coopnav::broadcast_bytes(&self.inner)
    }
    /// The 64-bit configuration fingerprint the frame tags are bound to
    /// (BLAKE3 of every field): nodes whose fingerprints differ reject each
    /// other's frames.
    #[getter]
    fn fingerprint(&self) -> u64 {
        coopnav::auth::config_fingerprint(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "FleetConfig(n_vehicles={}, variant='{}', n_max={}, n_transmit={}, dt={})",
            self.inner.n_vehicles,
            self.inner.variant.label(),
            self.inner.n_max,
            self.inner.n_transmit,
            crate::convert::pyf(self.inner.dt)
        )
    }
}
