"""The exceptions of ccg_coopnav: one hierarchy under :class:`CcgCoopnavError`.

Every error raised by the Rust library arrives as one of these classes, with
the Rust error's message as its text. Errors about the caller's input also
derive from :class:`ValueError`, so code that already catches ``ValueError``
keeps working.
"""


class CcgCoopnavError(Exception):
    """Base class of every error raised by ccg_coopnav."""


class DimensionError(CcgCoopnavError, ValueError):
    """Two sizes that must agree do not (for example a map with the wrong
    number of columns, or a direction of the wrong length)."""


class NonFiniteError(CcgCoopnavError, ValueError):
    """An input contained NaN or an infinity."""


class InvalidArgumentError(CcgCoopnavError, ValueError):
    """An argument is outside its domain (a negative radius, ``lo > hi``,
    an unknown block kind, a malformed set description, ...)."""


class EmptySetError(CcgCoopnavError):
    """The set was *proved* empty (a checked certificate), so the requested
    quantity does not exist."""


class UnboundedError(CcgCoopnavError):
    """The set is unbounded where the operation needs a bounded set."""


class NumericOverflowError(CcgCoopnavError, OverflowError):
    """An exact operation on finite data gave a value beyond the range of
    float64 (a translation of a set near 1.8e308, say): no set is returned."""


class SolveError(CcgCoopnavError):
    """The conic solver failed and no sound answer could be derived."""


class MessageError(CcgCoopnavError, ValueError):
    """A broadcast message could not be decoded (truncated, corrupted,
    ill-formed)."""


class ConfigError(CcgCoopnavError, ValueError):
    """A fleet configuration field is invalid."""


class SlotOrderError(CcgCoopnavError):
    """A node was stepped with a slot other than the next one."""


class NodeInputError(CcgCoopnavError, ValueError):
    """A node's input refers to something that does not exist or cannot be
    used (an unknown vehicle, malformed inputs)."""


# Shown as ccg_coopnav.DimensionError (where users import them from).
for _cls in (
    CcgCoopnavError,
    DimensionError,
    NonFiniteError,
    InvalidArgumentError,
    EmptySetError,
    UnboundedError,
    NumericOverflowError,
    SolveError,
    MessageError,
    ConfigError,
    SlotOrderError,
    NodeInputError,
):
    _cls.__module__ = "ccg_coopnav"
del _cls

__all__ = [
    "CcgCoopnavError",
    "DimensionError",
    "NonFiniteError",
    "InvalidArgumentError",
    "EmptySetError",
    "UnboundedError",
    "NumericOverflowError",
    "SolveError",
    "MessageError",
    "ConfigError",
    "SlotOrderError",
    "NodeInputError",
]
