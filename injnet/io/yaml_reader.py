"""Safe YAML reading with the line of every key, and bounded input.

Only YAML's safe constructors run (no object tags). Mappings remember the line of each key,
so that every error can say "file:line". The input is bounded: files up to ``MAX_BYTES``,
UTF-8 text only, and at most ``MAX_NODES`` nodes once aliases are expanded (an "alias bomb"
of nested anchors is refused before anything walks it).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import yaml

from ..core.errors import CircuitError

MAX_BYTES = 20_000_000
MAX_NODES = 2_000_000
#: what YAML counts as the end of a line (its line numbers count these)
_LINE_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")


class Map(dict):
    """A YAML mapping that remembers its line and the line of each key."""

    line: int = 0
    lines: dict[str, int]


class Seq(list):
    """A YAML sequence that remembers its line."""

    line: int = 0


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # C parser where available
    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        # an explicit tag on a value it does not fit (``!!float inf-and-more``, ``!!int x``):
        # PyYAML's constructors raise a bare ValueError or TypeError, with no line
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError, OverflowError) as err:
            tag = node.tag.rsplit(":", 1)[-1]
            text = node.value if isinstance(node.value, str) else ""
            shown = f" {text[:40]!r}{'...' if len(text) > 40 else ''}" if text else ""
            reason = " ".join(str(err).split())
            said = "" if not reason or (text and text[:20] in reason) else f" ({reason[:80]})"
            raise CircuitError(f"the value{shown} cannot be read as !!{tag}{said}",
                               f"line {node.start_mark.line + 1}") from None


def _mapping(loader: _Loader, node: yaml.MappingNode) -> Map:
    result = Map()
    result.line = node.start_mark.line + 1
    result.lines = {}
    loader.flatten_mapping(node)  # merge keys "<<"
    for key_node, value_node in node.value:
        line = key_node.start_mark.line + 1
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, str):
            kind = "a mapping or list" if isinstance(key, (dict, list)) else f"{key!r}"
            raise CircuitError(f"keys are names written as text, got {kind}", f"line {line}")
        if key in result:
            raise CircuitError(f"key '{key}' appears twice", f"line {line}")
        result[key] = loader.construct_object(value_node, deep=True)
        result.lines[key] = line
    return result


def _sequence(loader: _Loader, node: yaml.SequenceNode) -> Seq:
    result = Seq(loader.construct_object(child, deep=True) for child in node.value)
    result.line = node.start_mark.line + 1
    return result


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _sequence)


def _expanded_size(root: yaml.Node) -> int:
    """The number of nodes the document holds once every alias is expanded; a CircuitError
    for a node that holds itself (``a: &a [*a]``: no expansion ends)."""
    sizes: dict[int, int] = {}
    open_: set[int] = set()  # expanded, their children not yet counted: the ancestors
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        if id(node) in sizes:
            continue
        if not done and id(node) in open_:
            raise CircuitError("an alias (*name) inside the value it names: the value would "
                               "hold itself without end", f"line {node.start_mark.line + 1}")
        open_.add(id(node))
        children: list[yaml.Node] = []
        if isinstance(node, yaml.SequenceNode):
            children = list(node.value)
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        if done or not children:
            sizes[id(node)] = 1 + sum(sizes.get(id(c), 1) for c in children)
            if sizes[id(node)] > MAX_NODES:
                return sizes[id(node)]
            continue
        stack.append((node, True))
        stack.extend((c, False) for c in children if id(c) not in sizes)
    return sizes[id(root)]


def line_of(data: Any, key: str, default: int) -> int:
    """The line of ``key`` in a mapping read by ``load_yaml`` (``default`` if unknown)."""
    return getattr(data, "lines", {}).get(key, default)


def load_yaml(text: str, source: str) -> Any:
    """Parse YAML text; every error is a CircuitError located "source:line"."""
    try:
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            if _expanded_size(node) > MAX_NODES:
                raise CircuitError(f"the YAML holds more than {MAX_NODES:,} values once its "
                                   "aliases (*name) are expanded; write it without nested aliases",
                                   source)
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        # libyaml puts the end of a file that stops inside a collection one line further
        last = len(_LINE_BREAK.findall(text)) + 1
        line = f":{min(mark.line + 1, last)}" if mark else ""
        what = " ".join(str(err.problem or err.context or "").split())
        raise CircuitError(f"YAML syntax error: {what}", f"{source}{line}") from None
    except yaml.reader.ReaderError as err:
        line = text.count("\n", 0, max(err.position, 0)) + 1
        raise CircuitError(f"character {err.character!r} is not allowed in YAML (control "
                           "characters and non-text bytes)", f"{source}:{line}") from None
    except CircuitError as err:
        if err.where and err.where.startswith("line "):
            raise CircuitError(err.message, f"{source}:{err.where.split()[-1]}") from None
        raise
    except yaml.YAMLError as err:
        raise CircuitError(f"YAML error: {' '.join(str(err).split())}", source) from None
    except RecursionError:
        raise CircuitError("the YAML is nested too deeply", source) from None


def read_text(path: Path) -> str:
    """The text of a circuit file, with a clear error for what is not one."""
    where = str(path)
    try:
        if path.is_dir():
            raise CircuitError("is a directory, not a circuit file", where)
        if not path.exists():
            raise CircuitError("no such file", where)
        if not path.is_file():
            raise CircuitError("is not a regular file", where)
        if os.path.getsize(path) > MAX_BYTES:
            raise CircuitError(f"the file is larger than {MAX_BYTES // 1_000_000} MB", where)
        data = path.read_bytes()
    except OSError as err:
        raise CircuitError(f"cannot read circuit file: {err.strerror or err}", where) from None
    if len(data) > MAX_BYTES:
        raise CircuitError(f"the file is larger than {MAX_BYTES // 1_000_000} MB", where)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise CircuitError("not a UTF-8 text file (a binary file, or another encoding such as "
                           "UTF-16?)", f"{where}:{line}") from None
