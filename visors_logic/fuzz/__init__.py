"""``visors-logic fuzz``: property-based testing of the running agents (not the Z3 model).

The :class:`visors_logic.Agent` s of one spec (one per spacecraft, two or more) fly over a
faulty simulated ISL (one link per ordered pair); hypothesis's
stateful testing generates telemetry faults, link behaviour, bus and GNC events and ground
commands that respect the spec's environment assumptions, checks the named properties of
:mod:`visors_logic.verify.properties` after every tick, and shrinks a failure to a short trace.

* :mod:`.harness` - the World (agents, clock, link) and scenario replay;
* :mod:`.assumptions` - the environment assumptions as predicates on the concrete world;
* :mod:`.properties` - the named properties on runtime states and step outputs;
* :mod:`.machine` - the hypothesis RuleBasedStateMachine;
* :mod:`.runner` - a campaign (:func:`run_fuzz`), :mod:`.report` - text, JSON, scenario YAML;
* :mod:`.command` - the CLI subcommand.
"""
from .runner import FuzzOptions, FuzzResult, run_fuzz

__all__ = ["FuzzOptions", "FuzzResult", "run_fuzz"]
