//! Frame credentials (`coopnav::auth`): the fleet key, the mission id and
//! the two together, which every `Node` needs to tag and verify frames.

use coopnav::auth::{Credentials, FleetKey, MissionId};
use pyo3::prelude::*;

use crate::errors::invalid;

fn fixed<const N: usize>(data: &[u8], what: &str) -> PyResult<[u8; N]> {
    <[u8; N]>::try_from(data)
        .map_err(|_| invalid(format!("{what} needs {N} bytes, got {}", data.len())))
}

/// The fleet's secret: 32 bytes shared by every vehicle of the fleet. Its
/// ``repr`` never shows it; :meth:`to_hex` exists to write a key file.
#[pyclass(module = "ccg_coopnav", name = "FleetKey", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyFleetKey {
    inner: FleetKey,
}

#[pymethods]
impl PyFleetKey {
    /// A key from its 32 bytes (drawn from a cryptographic random source,
    /// e.g. ``secrets.token_bytes(32)``).
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(PyFleetKey {
            inner: FleetKey::from_bytes(fixed::<32>(data, "FleetKey")?),
        })
    }
    /// A key from 64 hexadecimal digits (surrounding whitespace ignored).
    #[staticmethod]
    fn from_hex(text: &str) -> PyResult<Self> {
        Ok(PyFleetKey {
            inner: FleetKey::from_hex(text).map_err(|e| invalid(e.to_string()))?,
        })
    }
    /// A key derived from a simulation seed. **Not a secret**: for
    /// simulations and tests only.
    #[staticmethod]
    fn for_simulation(seed: u64) -> Self {
        PyFleetKey {
            inner: FleetKey::for_simulation(seed),
        }
    }
    /// The key as 64 lowercase hex digits. Never log it.
    fn to_hex(&self) -> String {
        self.inner.to_hex()
    }
    fn __repr__(&self) -> &'static str {
        "FleetKey(<redacted>)"
    }
}

/// Identifies one mission of a fleet: 16 bytes drawn at random when the
/// mission starts and known to every node that joins it. Not secret.
#[pyclass(module = "ccg_coopnav", name = "MissionId", frozen, eq, hash)]
#[derive(Clone, PartialEq, Eq, Hash)]
pub(crate) struct PyMissionId {
    inner: MissionId,
}

#[pymethods]
impl PyMissionId {
    /// An identifier from its 16 bytes.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(PyMissionId {
            inner: MissionId::from_bytes(fixed::<16>(data, "MissionId")?),
        })
    }
    /// An identifier from 32 hexadecimal digits (surrounding whitespace ignored).
    #[staticmethod]
    fn from_hex(text: &str) -> PyResult<Self> {
        Ok(PyMissionId {
            inner: MissionId::from_hex(text).map_err(|e| invalid(e.to_string()))?,
        })
    }
    /// An identifier derived from a simulation seed (reproducible runs).
    #[staticmethod]
    fn for_simulation(seed: u64) -> Self {
        PyMissionId {
            inner: MissionId::for_simulation(seed),
        }
    }
    /// The identifier as 32 lowercase hex digits.
    fn to_hex(&self) -> String {
        self.inner.to_hex()
    }
    fn __repr__(&self) -> String {
        format!("MissionId.from_hex('{}')", self.inner.to_hex())
    }
}

/// What a node needs to tag and verify frames: the fleet key and the
/// mission. Frames tagged under other credentials (or another
/// configuration) never verify: they are rejected as ``"authentication"``.
#[pyclass(module = "ccg_coopnav", name = "Credentials", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyCredentials {
    pub(crate) inner: Credentials,
}

#[pymethods]
impl PyCredentials {
    #[new]
    fn new(key: &PyFleetKey, mission: &PyMissionId) -> Self {
        PyCredentials {
            inner: Credentials {
                key: key.inner.clone(),
                mission: mission.inner,
            },
        }
    }
    /// The key and mission of a simulation with ``seed`` (not secret).
    #[staticmethod]
    fn for_simulation(seed: u64) -> Self {
        PyCredentials {
            inner: Credentials::for_simulation(seed),
        }
    }
    /// The fleet key.
    #[getter]
    fn key(&self) -> PyFleetKey {
        PyFleetKey {
            inner: self.inner.key.clone(),
        }
    }
    /// The mission id.
    #[getter]
    fn mission(&self) -> PyMissionId {
        PyMissionId {
            inner: self.inner.mission,
        }
    }
    fn __repr__(&self) -> String {
        format!(
            "Credentials(key=FleetKey(<redacted>), mission=MissionId.from_hex('{}'))",
            self.inner.mission.to_hex()
        )
    }
}
