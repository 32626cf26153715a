"""Every error visors-logic reports, and the one place that maps them to exit codes.

A command ends in one of four ways, and the exit code says which, so CI can tell them apart:

* 0 ``EXIT_OK``: done - valid, proved, passed, written, up to date;
* 1 ``EXIT_FINDING``: the tool worked and found something - a property violated or not proved,
  a failed scenario expectation, stale generated files;
* 2 ``EXIT_BAD_INPUT``: the input is wrong - spec, scenario, command-line arguments, a file that
  is missing or unreadable; the message says where and how to fix it;
* 3 ``EXIT_INTERNAL``: a bug in visors-logic; the message says where to report it and
  ``--debug`` shows the traceback.

Classes, each with the common causes and the remedy in its docstring (in the style of
Hypothesis' ``errors.py``)::

    VisorsLogicError
    ├── BadInput                      exit 2
    │   ├── UsageError                  a bad command-line value
    │   └── SpecError                   located diagnostics in an input file (spec, scenario, ...)
    │       ├── ScenarioError             ... in a scenario or a replayed trace
    │       ├── FileProblem               a file that cannot be read as text
    │       │   ├── MissingFile
    │       │   ├── NotAFile                a directory, a FIFO, a device where a file belongs
    │       │   ├── SymlinkLoop
    │       │   └── UnreadableFile          permissions, not UTF-8
    │       └── ResourceLimit             file too large, alias expansion, nesting too deep
    │   (and, in their backends: codegen.model.CodegenError - a spec a backend cannot
    │    express; runtime.step.RuntimeBuildError - a spec the runtime cannot build)
    ├── Finding                       exit 1
    └── InternalError                 exit 3

Backends import this module; no backend imports :mod:`visors_logic.cli`. Code that finds a
problem raises the class that says whose problem it is; :func:`exit_code` turns any exception
into the exit code, and nothing else in the package holds an exit-code literal.

``Location`` and ``Diagnostic`` (file:line:column, message, fix) live here too, so a located
error can be built anywhere; :mod:`visors_logic.spec.errors` re-exports them for the loader.
"""
from __future__ import annotations

from dataclasses import dataclass

EXIT_OK = 0
EXIT_FINDING = 1
EXIT_BAD_INPUT = 2
EXIT_INTERNAL = 3
#: The reader of standard output went away (``visors-logic ... | head``) before the command
#: finished; shells report a tool ended by SIGPIPE the same way (128 + 13).
EXIT_BROKEN_PIPE = 141
#: Interrupted by Ctrl-C (128 + SIGINT), as shells report it.
EXIT_INTERRUPTED = 130

#: Exit codes by name, for ``--help`` and the README.
EXIT_CODES = {
    EXIT_OK: "success (valid, proved, passed, written, up to date)",
    EXIT_FINDING: "a finding: a property violated or not proved, a failed expectation, stale files",
    EXIT_BAD_INPUT: "bad input: spec, scenario, arguments, or a missing/unreadable file",
    EXIT_INTERNAL: "internal error: a bug in visors-logic (rerun with --debug, please report it)",
}

#: Where to report an internal error.
REPORT_TO = ("the visors-logic issue tracker (`issues` in the project); include the command line, "
             "the output of the same command with --debug, and the spec or scenario")


# ---------------------------------------------------------------- locations


@dataclass(frozen=True, order=True)
class Location:
    """A position in an input file; line and column are 1-based (0 = unknown)."""

    file: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.column}"
        return self.file


@dataclass(frozen=True)
class Diagnostic:
    """One problem: where it is, what is wrong, and what to do about it.

    ``severity`` is ``"error"`` (the input is refused) or ``"warning"`` (``check`` reports it;
    ``check --strict`` refuses it).
    """

    location: Location
    message: str
    hint: str = ""
    severity: str = "error"

    def __str__(self) -> str:
        text = f"{self.location}: {self.severity}: {self.message}"
        if self.hint:
            text += f"\n    fix: {self.hint}"
        return text

    def as_dict(self) -> dict:
        loc = self.location
        return {"file": loc.file, "line": loc.line, "column": loc.column, "severity": self.severity,
                "message": self.message, "fix": self.hint}


# ---------------------------------------------------------------- the hierarchy


class VisorsLogicError(Exception):
    """Base class of every error visors-logic raises on purpose.

    Catch this to handle anything the tool reports; :func:`exit_code` maps each subclass to
    the command's exit code.
    """

    exit_code = EXIT_INTERNAL

    def render(self) -> str:
        """The message a user sees (no traceback)."""
        return str(self)


class BadInput(VisorsLogicError):
    """The input is wrong, not the tool: exit 2.

    Common causes: a spec or scenario that does not validate, a command-line value that names
    nothing, a path that does not exist. Remedy: the message names the place and the fix.
    """

    exit_code = EXIT_BAD_INPUT


class UsageError(BadInput):
    """A command-line value is wrong (after argparse's own checks).

    Common causes: ``--mode`` naming a mode the spec does not have, ``--only`` naming an unknown
    property, a negative ``--bmc-depth``, ``--status x=2``. Remedy: the message lists the
    accepted values (with a close match when there is one); ``visors-logic COMMAND --help``.
    """

    def render(self) -> str:
        return f"visors-logic: error: {self}"


class MissingDependency(UsageError):
    """An optional part of visors-logic needs a package that is not installed.

    Common causes: ``sim --plot`` or campaign pictures without matplotlib (the ``plots``
    extra), ``campaign --scheduler`` without ``distributed`` (the ``campaign`` extra). Remedy:
    ``pip install 'visors-logic[EXTRA]'`` (the message names the extra); the README's test
    set-up installs every extra.
    """


class UnsupportedFormation(UsageError):
    """The command works on two-spacecraft formations and the spec declares more.

    Common causes: ``sim``, ``campaign``, ``falsify``, the promela backend or ``prove
    --cross-check spin`` on a spec whose mission.yaml lists three or more spacecraft
    (spec/hub3, spec/hub4). These run two agents over one inter-satellite link. Remedy:
    ``check``, ``prove``, ``decide``, ``generate``, ``report`` and ``fuzz`` take any number of
    members; ``visors-logic fleet`` simulates large formations (seed 002).
    """


def require_pair(spec, command: str) -> None:
    """Raise :class:`UnsupportedFormation` unless ``spec`` has exactly two spacecraft."""
    n = len(spec.spacecraft)
    if n != 2:
        raise UnsupportedFormation(
            f"{command} runs two spacecraft over one link; spec {spec.name!r} has {n} "
            f"({', '.join(s.id for s in spec.spacecraft)}). check, prove, decide, generate, "
            "report and fuzz take any number of members")


def require(module: str, extra: str):
    """Import ``module`` or raise :class:`MissingDependency` naming the extra that brings it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependency(f"{module} is not installed ({exc}); install it with "
                                f"pip install 'visors-logic[{extra}]'") from None


def pyplot():
    """matplotlib's pyplot on the non-interactive Agg backend (the ``plots`` extra)."""
    matplotlib = require("matplotlib", "plots")
    matplotlib.use("Agg")
    return require("matplotlib.pyplot", "plots")


class SpecError(BadInput):
    """An input file failed validation; ``diagnostics`` lists every problem, in file order.

    Raised by :func:`visors_logic.load_spec` with every problem found at once, so a broken spec
    is fixed in one pass. Each diagnostic says file:line:column, what is wrong, and the fix.

    Common causes: a YAML syntax error, a key the schema does not know, a name that refers to
    nothing (a mode, status, trigger), an expression that does not type-check, an L2 pattern of
    the wrong length, a number that is not finite or does not fit the generated code. Remedy:
    fix each reported place; ``visors-logic check SPEC_DIR`` re-checks without running anything.

    The name is historical: it is the class of every located input-file error (scenarios and
    replayed traces too), so ``except SpecError`` keeps catching what it always caught.
    """

    subject = "spec"

    def __init__(self, diagnostics: list[Diagnostic], subject: str | None = None):
        self.diagnostics = sorted(diagnostics, key=lambda d: d.location)
        if subject:
            self.subject = subject
        super().__init__(self.render())

    def render(self) -> str:
        errors = sum(d.severity == "error" for d in self.diagnostics) or len(self.diagnostics)
        lines = [str(d) for d in self.diagnostics]
        lines.append(f"{errors} error{'s' if errors != 1 else ''} in {self.subject}")
        return "\n".join(lines)

    def __reduce__(self):  # picklable across process pools
        return (type(self), (self.diagnostics, self.subject))


class ScenarioError(SpecError):
    """A simulation scenario (or a replayed prove/fuzz trace) failed validation.

    Common causes: a fault time that is negative, NaN or after the end of the run; an initial
    state the spec's rules forbid (both members active outside the ground-controlled regime); a
    mode, role, regime or status the spec does not declare; ``role_switches: lots`` where a
    count is needed. Remedy: fix each reported place; the checks of names need the spec, so
    pass ``--spec`` when the scenario's ``spec:`` key does not name it.
    """

    subject = "scenario"


class FileProblem(SpecError):
    """A file could not be read as text. Subclasses say why; the message names the path."""


class MissingFile(FileProblem):
    """A path that does not exist.

    Common causes: a typo, a relative path read from a different directory (paths inside a
    scenario are relative to the scenario file, not to the current directory). Remedy: pass an
    existing path.
    """


class NotAFile(FileProblem):
    """Something other than a regular file where a file belongs (a directory, FIFO, device).

    Remedy: pass the file inside the directory, or the spec directory itself where a spec is
    expected.
    """


class SymlinkLoop(FileProblem):
    """A symbolic link that points, directly or through others, back to itself.

    Remedy: ``ls -l`` the path and point the link at a real file.
    """


class UnreadableFile(FileProblem):
    """A file that exists but cannot be read: no permission, or not UTF-8 text.

    Remedy: ``chmod u+r`` it, or save it as UTF-8.
    """


class ResourceLimit(SpecError):
    """An input file exceeds a limit that keeps reading it fast and small.

    The YAML reader refuses, located and in well under a second: a file larger than
    :data:`visors_logic.spec.yamlsource.MAX_FILE_BYTES`, aliases (``*name``) that expand to
    more than ``MAX_EXPANDED_NODES`` values (a "billion laughs" file), and nesting deeper than
    ``MAX_DEPTH``. Common causes: a generated file pasted in whole, aliases of aliases. Remedy:
    write the values out, split the file, or flatten the nesting; no spec needs more.
    """


class Finding(VisorsLogicError):
    """The tool worked and found something the user asked it to look for: exit 1.

    Raised (or returned as exit code 1) for a property violated, bounded or unknown, a scenario
    expectation that failed, generated files that are stale. Remedy: read the report; a
    counterexample or the failing check says what happened.
    """

    exit_code = EXIT_FINDING


class InternalError(VisorsLogicError):
    """A bug in visors-logic: something no input should be able to cause. Exit 3.

    Any exception that is not a :class:`VisorsLogicError` is reported as this, with "this is a
    bug" and where to report it; ``--debug`` (or ``VISORS_LOGIC_DEBUG=1``) shows the
    traceback. Remedy: report it (see :data:`REPORT_TO`); meanwhile ``visors-logic check``
    may point at an unusual part of the input to work around.
    """

    exit_code = EXIT_INTERNAL

    def __init__(self, cause: BaseException | str):
        self.cause = cause
        text = cause if isinstance(cause, str) else f"{type(cause).__name__}: {cause}"
        super().__init__(text)

    def render(self) -> str:
        return (f"visors-logic: internal error: {self}\n"
                f"  this is a bug in visors-logic, not in your input; please report it to "
                f"{REPORT_TO}\n  rerun with --debug for the traceback")


def exit_code(exc: BaseException | None) -> int:
    """The exit code for a command that ended with ``exc`` (``None``: it succeeded).

    The only mapping from outcomes to exit codes in visors-logic.
    """
    if exc is None:
        return EXIT_OK
    if isinstance(exc, VisorsLogicError):
        return exc.exit_code
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_INTERRUPTED
    if isinstance(exc, BrokenPipeError):
        return EXIT_BROKEN_PIPE
    return EXIT_INTERNAL


def outcome(ok: bool) -> int:
    """Exit code of a command that ran to the end: 0 when ``ok``, else 1 (a finding)."""
    return EXIT_OK if ok else EXIT_FINDING
