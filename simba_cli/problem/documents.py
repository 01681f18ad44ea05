"""Reading YAML and JSON documents defensively: problem files, plan files and tree files.

Every reader bounds what it accepts before it builds anything (docs/problem-format.md, "Limits"): the file's
size, its nesting depth and, for YAML, how far aliases may expand; duplicate keys, which both parsers would
otherwise resolve silently as last-wins, are refused with the line of the second one. Every failure is a
`SpecError` naming the file (and the line, where the parser knows it).
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from simba_cli.errors import SpecError

MAX_PROBLEM_BYTES = 4 * 1024 * 1024
"""A problem file is at most 4 MiB (the shipped ones are 2-6 KiB)."""
MAX_DATA_BYTES = 256 * 1024 * 1024
"""A plan or tree file is at most 256 MiB (a 1,430-step plan of the underwater problem is 2 MiB)."""
MAX_NESTING = 32
"""Lists and mappings nest at most 32 deep (a problem file needs 7 levels, a plan file 5)."""
MAX_VALUES = 2_000_000
"""A YAML document holds at most 2,000,000 values after its aliases are expanded (a bound on alias bombs)."""


def read_text(path: str | Path, *, what: str = "problem file", limit: int = MAX_PROBLEM_BYTES) -> tuple[str, bytes]:
    """The UTF-8 text and raw bytes of `path`; SpecError for a missing, unreadable, oversized or binary file."""
    path = Path(path)
    file = str(path)
    try:
        if not path.exists():
            raise SpecError(f"cannot read {what}: no such file", file=file)
        if path.is_dir():
            raise SpecError(f"is a directory, not a {what}", file=file)
        size = path.stat().st_size
        if size > limit:
            raise SpecError(f"the {what} is {size:,} bytes; the limit is {limit:,}", file=file)
        with path.open("rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as err:
        raise SpecError(f"cannot read {what}: {err.strerror or err}", file=file) from None
    if len(raw) > limit:  # a file that grew, or a device without a size
        raise SpecError(f"the {what} is larger than the limit of {limit:,} bytes", file=file)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise SpecError(
            f"not UTF-8 text (an invalid byte at offset {err.start}): is it a binary file?", file=file
        ) from None
    if "\x00" in text:
        raise SpecError(f"not text: it holds a NUL byte at offset {text.index(chr(0))}", file=file)
    return text, raw


# ---------------------------------------------------------------------------------------------- JSON


class _DuplicateKeyError(Exception):
    pass


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKeyError(key)
        out[key] = value
    return out


def _unreadable(err: ValueError) -> str:
    """The message for a value the parser could not convert (an integer too long for Python, a bad date)."""
    if "digits" in str(err):
        return "a number has more digits than Python converts (4,300); finite numbers are at most 1e15 in magnitude"
    return f"a value cannot be read: {err}"


def parse_json(text: str, file: str) -> Any:
    """The JSON document in `text`: SpecError with line and column for a syntax error, the line of a duplicate
    key, or a document nested more than MAX_NESTING deep."""
    try:
        doc = json.loads(text, object_pairs_hook=_unique_pairs)
    except json.JSONDecodeError as err:
        hint = _json_hint(text, err)
        raise SpecError(
            f"not valid JSON: {err.msg} at line {err.lineno}, column {err.colno}{hint}", file=file
        ) from None
    except _DuplicateKeyError:
        raise SpecError(_json_duplicate(text), file=file) from None
    except RecursionError:
        raise SpecError(_too_deep(_json_deep_line(text)), file=file) from None
    except ValueError as err:
        raise SpecError(_unreadable(err), file=file) from None
    check_shape(doc, file)
    return doc


def _json_hint(text: str, err: json.JSONDecodeError) -> str:
    """Name the usual culprit: a comma right before a closing bracket (JSON allows no trailing comma)."""
    before = text[: err.pos].rstrip()
    if before.endswith(",") and text[err.pos : err.pos + 1] in ("}", "]"):
        line = text.count("\n", 0, len(before) - 1) + 1
        return f" (a trailing comma at line {line}: JSON allows none before '{text[err.pos]}')"
    return ""


_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[{}\[\]]')


def _json_duplicate(text: str) -> str:
    """The message for the first key that repeats within one JSON object (the text parsed up to it)."""
    stack: list[dict | None] = []
    for m in _JSON_TOKEN.finditer(text):
        token = m.group()
        if token in "{[":
            stack.append({} if token == "{" else None)
        elif token in "}]":
            if stack:
                stack.pop()
        elif stack and stack[-1] is not None and text[m.end() :].lstrip().startswith(":"):
            key = json.loads(token)
            line = _line(text, m.start())
            if key in stack[-1]:
                return (
                    f"duplicate key {key!r} at line {line}; the first is at line {stack[-1][key]}, and keys "
                    "must be unique"
                )
            stack[-1][key] = line
    return "duplicate key: keys of an object must be unique"


def _json_deep_line(text: str) -> int | None:
    """The line at which the JSON text's brackets first nest more than MAX_NESTING deep."""
    depth = 0
    for m in _JSON_TOKEN.finditer(text):
        token = m.group()
        if token in "{[":
            depth += 1
            if depth > MAX_NESTING:
                return _line(text, m.start())
        elif token in "}]":
            depth -= 1
    return None


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def _too_deep(line: int | None, where: str = "") -> str:
    at = f" at line {line}" if line else (f" at {where}" if where else "")
    return f"lists and mappings nest more than {MAX_NESTING} levels deep{at}; the limit is {MAX_NESTING}"


# ---------------------------------------------------------------------------------------------- YAML


class _Refused(yaml.MarkedYAMLError):
    """A YAML document the loader refuses (too deep, a duplicate key): what, where (the mark of the offending
    node) and why, rendered as "WHAT at line L, column C; WHY"."""

    def __init__(self, what: str, mark, why: str):
        super().__init__(problem=what, problem_mark=mark)
        self.why = why


class _SafeLoader(yaml.SafeLoader):
    """yaml.SafeLoader that bounds the nesting depth while composing and refuses duplicate mapping keys."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_NESTING:
                mark = self.peek_event().start_mark
                raise _Refused(
                    f"lists and mappings nest more than {MAX_NESTING} levels deep", mark, f"the limit is {MAX_NESTING}"
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # `<<: *base` merges; explicit keys override merged ones by design
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:
                    continue  # an unhashable key: the base class reports it
                if first is not None:
                    raise _Refused(
                        f"duplicate key {key!r}",
                        key_node.start_mark,
                        f"the first is at line {first.line + 1}, and keys must be unique",
                    )
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


def parse_yaml(text: str, file: str) -> Any:
    """The YAML document in `text` (safe tags only): SpecError with line and column for a syntax error, a
    duplicate key, a document nested more than MAX_NESTING deep or one whose aliases expand past MAX_VALUES."""
    loader = _SafeLoader(text)
    try:
        doc = loader.get_single_data()
    except _Refused as err:
        mark = err.problem_mark
        raise SpecError(
            f"{err.problem} at line {mark.line + 1}, column {mark.column + 1}; {err.why}", file=file
        ) from None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise SpecError(f"YAML syntax error{where}: {err.problem or err.context}", file=file) from None
    except yaml.YAMLError as err:
        raise SpecError(f"YAML error: {err}", file=file) from None
    except RecursionError:
        raise SpecError(_too_deep(None), file=file) from None
    except ValueError as err:
        raise SpecError(_unreadable(err), file=file) from None
    finally:
        loader.dispose()
    check_shape(doc, file, MAX_VALUES)
    return doc


def check_shape(doc: Any, file: str, max_values: int | None = None) -> None:
    """SpecError if `doc` nests more than MAX_NESTING deep or holds more than `max_values` values (counting
    what YAML aliases repeat; JSON has no aliases, so its size limit bounds its values); walks iteratively and
    stops at the first excess."""
    count = 0
    stack: list[tuple[Any, int, tuple]] = [(doc, 1, ())]  # value, depth, (parent's where, key)
    while stack:
        value, depth, where = stack.pop()
        items: Iterable[tuple[Any, Any]]
        if isinstance(value, dict):
            items = value.items()
        elif isinstance(value, list):
            items = enumerate(value)
        else:
            continue
        count += len(value)
        if max_values is not None and count > max_values:
            raise SpecError(
                f"the document holds more than {max_values:,} values (are YAML aliases repeating a large part of it?)",
                file=file,
            )
        if depth >= MAX_NESTING and value:
            raise SpecError(_too_deep(None, _where(where)), file=file)
        stack.extend((v, depth + 1, (where, k)) for k, v in items)


def _where(link: tuple) -> str:
    parts = []
    while link:
        link, key = link
        parts.append(f"[{key}]" if isinstance(key, int) else f".{key}")
    return "".join(reversed(parts)).lstrip(".")


def read_document(
    path: str | Path, *, what: str = "problem file", limit: int = MAX_PROBLEM_BYTES, json_only: bool = False
) -> tuple[Any, bytes]:
    """The parsed document of `path` and its raw bytes: JSON for `.json` files (or always, with `json_only`),
    YAML otherwise. An empty file is bad input."""
    text, raw = read_text(path, what=what, limit=limit)
    file = str(path)
    if not text.strip():
        raise SpecError("the file is empty", file=file)
    if json_only or Path(path).suffix.lower() == ".json":
        return parse_json(text, file), raw
    return parse_yaml(text, file), raw
