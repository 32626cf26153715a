"""Code generation: the IR compiled into artifacts that run or document the logic elsewhere.

One module per backend, all reading only the IR (:class:`visors_logic.spec.ir.Spec`) through the
shared, backend-neutral facts in :mod:`.model`:

* :mod:`.python_module` - a standalone Python module (decision, transitions, FD) for flight sims;
* :mod:`.c99`           - C99 header and source: const parallel-array tables and the functions;
* :mod:`.fprime`        - F Prime FPP parameter declarations and an ``fprime-prm-write`` JSON file;
* :mod:`.graphviz`      - DOT (and SVG via ``dot``) diagrams of modes, bus, regimes, the L2 flow;
* :mod:`.markdown`      - Markdown tables of every part of the spec.

:func:`.generate.generate` runs them and writes ``generated/<spec>/``; :mod:`.command` adds the
``visors-logic generate`` subcommand. Every output is deterministic: byte-identical on rerun.
"""
from .model import CodegenError

__all__ = ["CodegenError"]
