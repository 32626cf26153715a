"""Moved to :mod:`visors_logic.semantics.ops` (the one step definition's operations)."""
from ..semantics.ops import PyOps, Z3Ops  # noqa: F401
