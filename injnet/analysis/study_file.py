"""A study's table on disk: rows appended as runs finish, read back to resume, sorted at the end.

The file is a valid CSV at every moment (the header first, then whole lines, flushed one by
one), so an interrupted study leaves its finished rows; resuming keeps them as they are and
adds the missing ones; when every row is there the file is rewritten in the order of the
points, so a resumed study ends with the same file as one that ran without a break.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Sequence
from pathlib import Path

from ..core.errors import InjnetError


def cell(value: object) -> str:
    """One value as the table writes it (12 significant digits; empty for none)."""
    if value is None:
        return ""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return str(bool(value))
    if isinstance(value, (int, float)) or hasattr(value, "dtype"):
        return f"{float(value):.12g}"  # type: ignore[arg-type]
    return " ".join(str(value).split())  # one line, whatever the message


def _line(values: Sequence[str]) -> str:
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow(values)
    return out.getvalue()


class StudyFile:
    """The CSV of a study with a fixed header; each point is known by its input cells."""

    def __init__(self, path: str | Path, header: Sequence[str], keys: Sequence[tuple[str, ...]]):
        self.path = Path(path)
        self.header = list(header)
        self._index = {key: k for k, key in enumerate(keys)}
        self._inputs = len(keys[0]) if keys else 0
        self._lines: dict[int, str] = {}
        self._handle = None

    def resume(self) -> set[int]:
        """The points the file already has (their lines are kept as written). An existing file
        must have this study's header; a last line cut off by a kill is dropped."""
        if not self.path.exists():
            return set()
        text = self.path.read_text()
        if text and not text.endswith("\n"):
            text = text[: text.rfind("\n") + 1]
        rows = list(csv.reader(io.StringIO(text)))
        if not rows or rows[0] != self.header:
            raise InjnetError(f"--resume: {self.path} is not a table of this study (its columns "
                              "differ); give another --out or run without --resume")
        width = len(self.header)
        strangers = 0
        for line, row in zip(text.splitlines(keepends=True)[1:], rows[1:]):
            index = self._index.get(tuple(row[:self._inputs]))
            if index is None or len(row) != width:
                strangers += 1
            else:
                self._lines[index] = line
        if strangers:
            raise InjnetError(f"--resume: {strangers} row(s) of {self.path} are not points of this "
                              "study (were its values changed?); give another --out")
        return set(self._lines)

    def open(self) -> None:
        """Start the file afresh with the kept lines (header first)."""
        self._handle = open(self.path, "w", newline="")
        self._handle.write(_line(self.header) + "".join(self._lines.values()))
        self._handle.flush()

    def append(self, index: int, values: Sequence[object]) -> None:
        line = _line([cell(v) for v in values])
        self._lines[index] = line
        self._handle.write(line)  # type: ignore[union-attr]
        self._handle.flush()  # type: ignore[union-attr]

    def close(self, complete: bool) -> None:
        """Close; when ``complete``, rewrite the rows in the order of the points (atomically)."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None
        if complete:
            partial = self.path.with_name(self.path.name + ".partial")
            partial.write_text(_line(self.header) + "".join(self._lines[k] for k in sorted(self._lines)))
            os.replace(partial, self.path)

    def rows(self) -> dict[int, dict[str, str]]:
        """The kept lines as {point: {column: cell}}."""
        return {k: dict(zip(self.header, next(csv.reader([line]))))
                for k, line in self._lines.items()}
