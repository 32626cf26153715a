"""Moved to :mod:`visors_logic.semantics.exprs`."""
from ..semantics.exprs import OpsBackend, interpret, to_z3, z3_vars  # noqa: F401
