"""ccg_coopnav: certified constrained convex generators and a cooperative
navigation observer, compiled from the Rust crates ccg-core, ccg-reduce and
coopnav.

A constrained convex generator (CCG) is the set

    Z = { G ξ + c : A ξ = b, ξ ∈ C_1 × … × C_p } ⊂ ℝⁿ

with each ``C_j`` a unit ℓ∞, ℓ2 or ℓ1 ball, a second-order cone or an
orthant (:class:`Block`). :class:`Ccg` has the exact operations (linear map,
Minkowski sum, intersection, Cartesian product, ...) and certified queries:
every number that comes from the conic solver is checked (support values
are weak-duality bounds, emptiness is claimed only with a checked
certificate), so outer bounds are outer bounds.

Arrays go in as anything numpy can read and come out as ``float64`` numpy
arrays. Errors are the exceptions of the :class:`CcgCoopnavError`
hierarchy, carrying the Rust message.
"""

from ._errors import (
    CcgCoopnavError,
    ConfigError,
    DimensionError,
    EmptySetError,
    InvalidArgumentError,
    MessageError,
    NodeInputError,
    NonFiniteError,
    NumericOverflowError,
    SlotOrderError,
    SolveError,
    UnboundedError,
)
from ._native import (
    AreaBounds,
    Block,
    Ccg,
    Containment,
    Credentials,
    Emptiness,
    FleetConfig,
    FleetKey,
    IntervalHull,
    Measurement,
    MissionId,
    Node,
    Polygon,
    RangeBearing,
    RangeBearingNoise,
    SupportBound,
    VolumeBounds,
    __version__,
    annular_sector_polygon,
    decode_message,
    enclosing_polygon,
    encode_message,
    message_bits,
    message_bytes,
    numbers_per_message,
    position_set,
    range_bearing_set,
    reduce_outer,
    reduce_planar,
    sector_bounds,
    sector_hull_area,
    simplify_exact,
    tangent_polygon_area,
    trapezoid_area,
)

__all__ = [
    "AreaBounds",
    "Block",
    "Ccg",
    "CcgCoopnavError",
    "ConfigError",
    "Containment",
    "Credentials",
    "DimensionError",
    "Emptiness",
    "EmptySetError",
    "FleetConfig",
    "FleetKey",
    "IntervalHull",
    "InvalidArgumentError",
    "Measurement",
    "MessageError",
    "MissionId",
    "Node",
    "NodeInputError",
    "NonFiniteError",
    "NumericOverflowError",
    "Polygon",
    "RangeBearing",
    "RangeBearingNoise",
    "SlotOrderError",
    "SolveError",
    "SupportBound",
    "UnboundedError",
    "VolumeBounds",
    "__version__",
    "annular_sector_polygon",
    "decode_message",
    "enclosing_polygon",
    "encode_message",
    "message_bits",
    "message_bytes",
    "numbers_per_message",
    "position_set",
    "range_bearing_set",
    "reduce_outer",
    "reduce_planar",
    "sector_bounds",
    "sector_hull_area",
    "simplify_exact",
    "tangent_polygon_area",
    "trapezoid_area",
]
