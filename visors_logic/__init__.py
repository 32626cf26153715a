"""visors-logic: one YAML spec of a formation's fault management, many verified backends.

The public API is small:

* :func:`load_spec` reads and validates a spec directory into the typed, frozen IR
  (:class:`Spec`), raising :class:`SpecError` with located diagnostics;
* :class:`Runtime` is the compiled, pure step function of one member;
* :class:`Agent` is one spacecraft's payload software (telemetry, FD, FR, PSM) around it;
* :class:`PayloadStateMachine` is the same mode/regime/role logic as ``transitions`` machines.
"""
from .runtime.agent import Agent
from .runtime.psm import PayloadStateMachine
from .runtime.state import AgentState, Decision, GroundCommand, StepInputs, StepOutputs
from .runtime.step import Runtime
from .spec.errors import Diagnostic, SpecError
from .spec.ir import Spec
from .spec.load import load_spec

__all__ = [
    "Agent", "AgentState", "Decision", "Diagnostic", "GroundCommand", "PayloadStateMachine",
    "Runtime", "Spec", "SpecError", "StepInputs", "StepOutputs", "load_spec",
]
__version__ = "0.1.0"
