"""Spec errors that point at a file, line and column and say how to fix the problem.

Every problem found in a spec is collected as a :class:`Diagnostic`; the front end reports all
of them at once in a :class:`SpecError` instead of stopping at the first, so a user fixes a
broken spec in one pass.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class Location:
    """A position in a spec file; line and column are 1-based (0 = unknown)."""

    file: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.column}"
        return self.file


@dataclass(frozen=True)
class Diagnostic:
    """One problem: where it is, what is wrong, and what to do about it."""

    location: Location
    message: str
    hint: str = ""

    def __str__(self) -> str:
        text = f"{self.location}: error: {self.message}"
        if self.hint:
            text += f"\n    fix: {self.hint}"
        return text


class SpecError(Exception):
    """A spec failed to load; ``diagnostics`` lists every problem found, in file order."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = sorted(diagnostics, key=lambda d: d.location)
        super().__init__(self.render())

    def render(self) -> str:
        count = len(self.diagnostics)
        lines = [str(d) for d in self.diagnostics]
        lines.append(f"{count} error{'s' if count != 1 else ''} in spec")
        return "\n".join(lines)


class Collector:
    """Accumulates diagnostics while a spec is checked; raises them together at the end."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []

    def error(self, location: Location, message: str, hint: str = "") -> None:
        self.diagnostics.append(Diagnostic(location, message, hint))

    def raise_if_any(self) -> None:
        if self.diagnostics:
            raise SpecError(self.diagnostics)

    def __bool__(self) -> bool:
        return bool(self.diagnostics)
