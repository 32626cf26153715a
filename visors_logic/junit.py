"""JUnit XML that strict consumers accept (one writer for every command that reports tests).

Written to the shape of the Apache Ant JUnit schema (the "JUnit.xsd" Jenkins, GitLab, Azure
DevOps and the test-report actions validate against) plus the attributes the lenient readers
use: a ``<testsuites>`` root with totals; each ``<testsuite>`` with ``name``, ``tests``,
``failures``, ``errors``, ``skipped``, ``time``, ``timestamp`` (ISO 8601, no time zone, as the
schema's ``xs:dateTime`` pattern asks), ``hostname``, ``id`` and ``package``, its
``<properties>``, and ``<system-out>`` / ``<system-err>`` (required by the schema); each
``<testcase>`` with ``name``, ``classname``, ``time``, ``file`` and ``line`` (GitLab and the
annotation actions link a failure to file:line through them), and at most one of
``<failure message type>`` / ``<error>`` / ``<skipped message>``.
"""
from __future__ import annotations

import datetime as _dt
import socket
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from xml.sax.saxutils import escape, quoteattr


@dataclass
class Case:
    name: str
    classname: str
    seconds: float = 0.0
    file: str = ""
    line: int = 0
    failure: tuple[str, str, str] | None = None   # (type, message, text)
    error: tuple[str, str, str] | None = None     # (type, message, text)
    skipped: str | None = None                    # the reason
    stdout: str = ""


@dataclass
class Suite:
    name: str
    cases: Sequence[Case]
    package: str = ""
    properties: Mapping[str, str] = field(default_factory=dict)
    timestamp: _dt.datetime | None = None  # default: now (UTC)
    hostname: str | None = None            # default: this machine's name

    def counts(self) -> dict[str, int]:
        return {"tests": len(self.cases), "failures": sum(c.failure is not None for c in self.cases),
                "errors": sum(c.error is not None for c in self.cases),
                "skipped": sum(c.skipped is not None for c in self.cases)}


def _stamp(t: _dt.datetime | None) -> str:
    t = t or _dt.datetime.now(_dt.UTC)
    if t.tzinfo is not None:
        t = t.astimezone(_dt.UTC).replace(tzinfo=None)
    return t.replace(microsecond=0).isoformat()


def _attrs(**values: object) -> str:
    return " ".join(f"{k}={quoteattr(str(v))}" for k, v in values.items())


def to_xml(suites: Iterable[Suite], name: str = "visors-logic") -> str:
    suites = list(suites)
    host = socket.gethostname() or "localhost"
    out = ['<?xml version="1.0" encoding="UTF-8"?>']
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    body: list[str] = []
    total_time = 0.0
    first_stamp = None
    for k, s in enumerate(suites):
        c = s.counts()
        for key in totals:
            totals[key] += c[key]
        seconds = sum(case.seconds for case in s.cases)
        total_time += seconds
        stamp = _stamp(s.timestamp)
        first_stamp = first_stamp or stamp
        body.append("  <testsuite " + _attrs(name=s.name, tests=c["tests"], failures=c["failures"], errors=c["errors"],
                                             skipped=c["skipped"], time=f"{seconds:.3f}", timestamp=stamp,
                                             hostname=s.hostname or host, id=k, package=s.package or s.name) + ">")
        body.append("    <properties>")
        for key, value in s.properties.items():
            body.append(f"      <property {_attrs(name=key, value=value)}/>")
        body.append("    </properties>")
        for case in s.cases:
            extra = {"file": case.file} if case.file else {}
            if case.file and case.line:
                extra["line"] = str(case.line)
            body.append("    <testcase " + _attrs(name=case.name, classname=case.classname,
                                                  time=f"{case.seconds:.3f}", **extra) + ">")
            if case.failure is not None:
                kind, message, text = case.failure
                body.append(f"      <failure {_attrs(message=message, type=kind)}>{escape(text)}</failure>")
            elif case.error is not None:
                kind, message, text = case.error
                body.append(f"      <error {_attrs(message=message, type=kind)}>{escape(text)}</error>")
            elif case.skipped is not None:
                body.append(f"      <skipped {_attrs(message=case.skipped)}/>")
            if case.stdout:
                body.append(f"      <system-out>{escape(case.stdout)}</system-out>")
            body.append("    </testcase>")
        body.append("    <system-out></system-out>")
        body.append("    <system-err></system-err>")
        body.append("  </testsuite>")
    out.append("<testsuites " + _attrs(name=name, tests=totals["tests"], failures=totals["failures"],
                                       errors=totals["errors"], skipped=totals["skipped"], time=f"{total_time:.3f}",
                                       timestamp=first_stamp or _stamp(None)) + ">")
    out += body
    out.append("</testsuites>")
    return "\n".join(out) + "\n"
