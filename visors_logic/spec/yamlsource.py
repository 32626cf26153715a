"""Read YAML with the position of every mapping key and sequence item.

The loader is :class:`yaml.SafeLoader` (the constructor behind ``yaml.safe_load``), extended only
to record where nodes start: no tags beyond the safe set, no object construction. Mappings come
back as :class:`Node` dicts and sequences as :class:`Seq` lists that remember their locations, so
every later check can point at the exact line and column of a bad value.
"""
from __future__ import annotations

from typing import Any

import yaml

from .errors import Diagnostic, Location, SpecError


class Node(dict):
    """A YAML mapping that knows where it and each of its keys and values start."""

    __slots__ = ("loc", "key_locs", "value_locs")

    def __init__(self, loc: Location):
        super().__init__()
        self.loc = loc
        self.key_locs: dict[Any, Location] = {}
        self.value_locs: dict[Any, Location] = {}

    def at(self, key: Any) -> Location:
        """Where the value of ``key`` starts (the mapping itself if the key is absent)."""
        return self.value_locs.get(key, self.key_locs.get(key, self.loc))

    def key_at(self, key: Any) -> Location:
        return self.key_locs.get(key, self.loc)


class Seq(list):
    """A YAML sequence that knows where it and each item start."""

    __slots__ = ("loc", "item_locs")

    def __init__(self, loc: Location):
        super().__init__()
        self.loc = loc
        self.item_locs: list[Location] = []

    def at(self, index: int) -> Location:
        return self.item_locs[index] if 0 <= index < len(self.item_locs) else self.loc


def _loc(file: str, node: yaml.Node) -> Location:
    mark = node.start_mark
    return Location(file, mark.line + 1, mark.column + 1)


class _LocatingLoader(yaml.SafeLoader):
    """SafeLoader that builds :class:`Node`/:class:`Seq` and rejects duplicate keys."""

    spec_file = "<spec>"

    def construct_mapping(self, node, deep=False):  # type: ignore[override]
        if not isinstance(node, yaml.MappingNode):
            raise yaml.constructor.ConstructorError(
                None, None, f"expected a mapping node, but found {node.id}", node.start_mark
            )
        self.flatten_mapping(node)
        result = Node(_loc(self.spec_file, node))
        for key_node, value_node in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark,
                    "found an unhashable key", key_node.start_mark) from None
            if key in result:
                first = result.key_locs[key]
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark,
                    f"found duplicate key {key!r} (first defined at line {first.line})",
                    key_node.start_mark)
            result[key] = self.construct_object(value_node, deep=True)
            result.key_locs[key] = _loc(self.spec_file, key_node)
            result.value_locs[key] = _loc(self.spec_file, value_node)
        return result

    def construct_yaml_map(self, node):  # type: ignore[override]
        yield self.construct_mapping(node, deep=True)

    def construct_yaml_seq(self, node):  # type: ignore[override]
        result = Seq(_loc(self.spec_file, node))
        yield result
        for item in node.value:
            result.append(self.construct_object(item, deep=True))
            result.item_locs.append(_loc(self.spec_file, item))


# PyYAML follows YAML 1.1, where "1e9" and "1.0e9" are strings; YAML 1.2 (and every engineer)
# reads them as numbers. Resolve them as floats so a threshold is never silently text.
import re as _re  # noqa: E402

_LocatingLoader.yaml_implicit_resolvers = {
    key: list(value) for key, value in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_LocatingLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    _re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))

_LocatingLoader.add_constructor("tag:yaml.org,2002:map", _LocatingLoader.construct_yaml_map)
_LocatingLoader.add_constructor("tag:yaml.org,2002:seq", _LocatingLoader.construct_yaml_seq)


def load_yaml(text: str, file: str) -> Any:
    """Parse one YAML document; raise :class:`SpecError` located at the syntax problem."""

    loader_cls = type("_Loader", (_LocatingLoader,), {"spec_file": file})
    try:
        # The reader checks for unprintable characters while the loader is constructed.
        loader = loader_cls(text)
    except yaml.reader.ReaderError as exc:
        before = text[:exc.position]
        loc = Location(file, before.count("\n") + 1, len(before) - (before.rfind("\n") + 1) + 1)
        char = f" (character #x{exc.character:04x})" if isinstance(exc.character, int) else ""
        raise SpecError([Diagnostic(loc, f"invalid YAML: {exc.reason}{char}",
                                    "remove the control character: specs are plain UTF-8 text")]) from None
    try:
        return loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        loc = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
        problem = exc.problem or exc.context or "invalid YAML"
        raise SpecError([Diagnostic(loc, f"invalid YAML: {problem}",
                                    _yaml_hint(problem))]) from None
    except yaml.YAMLError as exc:
        raise SpecError([Diagnostic(Location(file), f"invalid YAML: {exc}",
                                    "check the file is UTF-8 YAML")]) from None
    finally:
        loader.dispose()


def _yaml_hint(problem: str) -> str:
    if "duplicate key" in problem:
        return "remove or rename one of the two keys"
    if "'\\t'" in problem:
        return "indent with spaces, not tabs"
    if "mapping values are not allowed" in problem:
        return "quote a value that contains ': ', or fix the indentation"
    if "could not find expected ':'" in problem or "expected <block end>" in problem:
        return "check indentation and that each key is followed by ':'"
    if "could not determine a constructor" in problem:
        return "remove the YAML tag: specs use plain YAML values only"
    return "fix the YAML syntax at this position"
