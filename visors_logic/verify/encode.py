"""Moved to :mod:`visors_logic.semantics.member` (the one step definition)."""
from ..semantics.member import ACTIONS, LEVELS, MODE_RESPONSES, NONE, ROLE_RESPONSES, Domains, MemberEncoding, State  # noqa: F401
