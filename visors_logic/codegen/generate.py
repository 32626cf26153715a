"""Run the backends and write ``generated/<spec>/`` deterministically.

:func:`build` turns a spec into ``{relative path: bytes}`` (nothing written); :func:`generate`
writes that into a directory - only files whose bytes changed, so timestamps stay put - or, with
``check=True``, only compares and reports what is stale. Outputs carry no time stamps and no
paths, iterate nothing in hash order, and format floats by shortest round trip, so two runs give
byte-identical files. SVGs come from Graphviz ``dot``; without it the DOT files are still written
and the caller is told how to get the SVGs.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..spec import ir
from . import c99, fprime, graphviz, markdown, python_module
from .model import CodegenError, Model

BACKENDS = ("python", "c", "fprime", "graphviz", "markdown")
# Backends written only on request (--backend NAME), not by default: promela (the formation for SPIN).
OPTIONAL_BACKENDS = ("promela",)
_IGNORED_PARTS = ("__pycache__",)


@dataclass
class Build:
    files: dict[str, bytes]                     # relative posix path -> content
    missing_svg: list[str] = field(default_factory=list)  # SVGs that could not be rendered (no dot)
    skipped_svg: list[str] = field(default_factory=list)  # SVGs not rendered on request (svg=False)
    notes: list[str] = field(default_factory=list)
    dot_version: str | None = None


@dataclass
class Result:
    out_dir: Path
    build: Build
    written: list[str] = field(default_factory=list)
    unchanged: list[str] = field(default_factory=list)
    stale: list[str] = field(default_factory=list)     # check mode: differ or missing
    extra: list[str] = field(default_factory=list)     # files in out_dir that generate does not make

    @property
    def ok(self) -> bool:
        return not self.stale and not self.extra


def build(spec: ir.Spec, backends: Sequence[str] = BACKENDS, svg: bool = True,
          fprime_deployment: str | None = None) -> Build:
    """All artifacts of the chosen backends; raises :class:`CodegenError` listing every problem.

    ``fprime_deployment`` names the F´ example deployment whose instances the params JSON
    names (default ``<Spec>Deployment``)."""
    unknown = [b for b in backends if b not in BACKENDS + OPTIONAL_BACKENDS]
    if unknown:
        raise ValueError(f"unknown backend(s) {', '.join(unknown)}; use {', '.join(BACKENDS + OPTIONAL_BACKENDS)}")
    model = Model(spec)
    texts: dict[str, str] = {}
    errors: list[CodegenError] = []
    generators = {"python": python_module.generate, "c": c99.generate,
                  "fprime": lambda m: fprime.generate(m, fprime_deployment),
                  "graphviz": graphviz.generate, "markdown": markdown.generate,
                  "promela": _promela}
    for name in BACKENDS + OPTIONAL_BACKENDS:
        if name not in backends:
            continue
        try:
            texts.update(generators[name](model))
        except CodegenError as exc:
            errors.append(exc)
    if errors:
        problems = list(dict.fromkeys(p for e in errors for p in e.problems))  # each problem once
        raise CodegenError(", ".join(e.backend for e in errors), problems)
    result = Build({path: text.encode("utf-8") for path, text in texts.items()})
    dots = sorted((p, t) for p, t in texts.items() if p.endswith(".dot"))
    svg_paths = [p[:-4] + ".svg" for p, _ in dots]
    if not svg:
        result.skipped_svg = svg_paths  # known outputs, deliberately not rendered (--no-svg)
    elif dots:
        dot = graphviz.dot_binary()
        rendered = graphviz.render_svg([(p, t) for p, t in dots], dot) if dot else None
        if rendered is None:
            result.missing_svg = svg_paths
            result.notes.append(graphviz.INSTALL_HINT)
        else:
            result.dot_version = graphviz.dot_version(dot)
            for (path, _), svg_path in zip(dots, svg_paths):
                result.files[svg_path] = rendered[path]
    index = _index(model, backends, sorted(set(result.files) | set(result.missing_svg) | set(result.skipped_svg)))
    result.files["README.md"] = index.encode("utf-8")
    result.files = dict(sorted(result.files.items()))
    return result


def _promela(model: Model) -> dict[str, str]:
    from ..errors import require_pair
    from . import promela  # imports Z3: only when asked for
    require_pair(model.spec, "the promela backend (SPIN's formation)")
    return promela.generate(model)


def generate(spec: ir.Spec, out_dir: Path, backends: Sequence[str] = BACKENDS, svg: bool = True,
             check: bool = False, fprime_deployment: str | None = None) -> Result:
    """Write (or, with ``check``, compare) the artifacts in ``out_dir``."""
    out_dir = Path(out_dir)
    made = build(spec, backends, svg, fprime_deployment)
    result = Result(out_dir, made)
    for rel, data in made.files.items():
        path = out_dir / rel
        current = path.read_bytes() if path.is_file() else None
        if current == data:
            result.unchanged.append(rel)
        elif check:
            result.stale.append(rel)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            result.written.append(rel)
    if set(backends) == set(BACKENDS):
        known = set(made.files) | set(made.missing_svg) | set(made.skipped_svg)
        result.extra = [rel for rel in _existing(out_dir) if rel not in known]
    return result


def _existing(root: Path) -> list[str]:
    if not root.is_dir():
        return []
    out = []
    for path in sorted(root.rglob("*")):
        if path.is_file() and not any(part in _IGNORED_PARTS for part in path.relative_to(root).parts) \
                and path.suffix != ".pyc":
            out.append(path.relative_to(root).as_posix())
    return out


_DESCRIPTIONS = {
    "python": "standalone Python module: decide(), fire(), regime_fire(), bus_fire(), "
              "role_switch_accepted(), FaultDetector; tables as data (no YAML, Z3 or transitions import)",
    ".h": "C99 header: enums, table structs, function prototypes",
    ".c": "C99 source: the const parallel-array tables and the functions (no dynamic memory, no recursion)",
    "Topology.fpp": "F Prime FPP: an example deployment topology with one instance of each component",
    "FrameworkStubs.fpp": "NOT part of the model: minimal F Prime framework definitions, to check the FPP "
                          "outside an F Prime project",
    ".fpp": "F Prime FPP: enums, array types and the FD / FR components with the tables as `param` defaults",
    ".json": "parameter values for `fprime-prm-write` ({deployment.instance: {parameter: value}})",
    "PARAMETERS.md": "how each F Prime parameter maps to the spec",
    ".dot": "Graphviz source",
    ".svg": "rendered by Graphviz `dot`",
    "docs/": "Markdown tables",
    ".pml": "Promela model of the restricted formation for SPIN (`prove --cross-check spin`)",
}


def _index(model: Model, backends: Iterable[str], paths: list[str]) -> str:
    lines = [f"# Generated from spec `{model.name}`", ""]
    lines += [f"> {line}" for line in model.header_lines()]
    lines += ["", f"Regenerate with `visors-logic generate spec/{model.name}`; "
              f"`visors-logic generate spec/{model.name} --check` fails when these files are stale.", "",
              "| file | what it is |", "|---|---|"]
    for path in paths:
        if path.startswith("python/"):
            what = _DESCRIPTIONS["python"]
        elif path.endswith("PARAMETERS.md"):
            what = _DESCRIPTIONS["PARAMETERS.md"]
        elif path.endswith("FrameworkStubs.fpp"):
            what = _DESCRIPTIONS["FrameworkStubs.fpp"]
        elif path.endswith("Topology.fpp"):
            what = _DESCRIPTIONS["Topology.fpp"]
        elif path.startswith("docs/"):
            what = _DESCRIPTIONS["docs/"] + ": " + path[5:-3].replace("_", " ")
        else:
            what = next((v for k, v in _DESCRIPTIONS.items() if k.startswith(".") and path.endswith(k)), "")
        lines.append(f"| [`{path}`]({path}) | {what} |")
    lines.append("")
    return "\n".join(lines)
