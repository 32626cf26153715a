"""``visors-logic report``: one self-contained HTML page about a spec.

The page (:mod:`.html`) holds the spec's diagrams as inline SVG (Graphviz, from
:mod:`visors_logic.codegen.graphviz`), the L2 table ([FM] Figure 13), every property with its
verdict, method, engines, assumptions and counterexample table (from
:func:`visors_logic.verify.prove`), and the results of the scenarios asked for, with their plots
inlined as PNG (from :mod:`visors_logic.sim`). Nothing is fetched when the page is opened: no
script, stylesheet, font or image outside the file.
"""
from .html import ScenarioReport, render

__all__ = ["render", "ScenarioReport"]
