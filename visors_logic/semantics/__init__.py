"""The one step semantics of a member, written once over an operations interface.

:mod:`.member` defines one member's step (assert handler, bus, ground commands, received role
messages, fault response, auto-switch, GNC events, outgoing messages) against the primitives of
:mod:`.ops`. Instantiated with :class:`~.ops.PyOps` it *is* the runtime
(:class:`visors_logic.runtime.step.Runtime` is a thin adapter around it); instantiated with
:class:`~.ops.Z3Ops` it is the transition relation of the formation proofs
(:mod:`visors_logic.verify.formation`). :mod:`.exprs` interprets the spec's expression language
over the same primitives.
"""
