"""The line of a field in a model file's text (``tomllib`` gives no positions)."""

from __future__ import annotations

import re

from .spec import TRANSFORMS

__all__ = ["Locator"]

_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-]+)\s*\]\]?\s*(?:#.*)?$")
_PATH_PART = re.compile(r"([A-Za-z0-9_\-]+)(?:\[(\d+)\])?")
_OPS = "|".join(TRANSFORMS)


def _outside_strings(lines: list[str]) -> list[str]:
    """`lines` with those that begin inside a multi-line string (``\"\"\"`` or ``'''``)
    blanked, so that text in a string is never taken for a header or a key."""
    out, inside = [], None
    for line in lines:
        out.append("" if inside else line)
        i = 0
        while i < len(line):
            if inside:
                end = line.find(inside, i)
                while end > 0 and inside == '"""' and _escaped(line, end):
                    end = line.find(inside, end + 1)
                if end < 0:
                    break
                i, inside = end + 3, None
                continue
            char = line[i]
            if char == "#":
                break
            if line.startswith(('"""', "'''"), i):
                inside, i = line[i:i + 3], i + 3
                continue
            if char in "\"'":  # a one-line string: skip to its end
                i += 1
                while i < len(line) and line[i] != char:
                    i += 2 if char == '"' and line[i] == "\\" else 1
            i += 1
    return out


def _escaped(line: str, index: int) -> bool:
    backslashes = len(line[:index]) - len(line[:index].rstrip("\\"))
    return backslashes % 2 == 1


class Locator:
    """The line of a field, by a light scan of the text for table headers and keys.

    It recognizes ``[[subarea]]`` headers, their sub-tables (``[subarea.section]``,
    ``[[subarea.transforms]]``) and ``key =`` lines; a model written as inline
    arrays only gets no line, which is allowed ("where possible").
    """

    def __init__(self, text: str):
        self.lines = _outside_strings(text.splitlines())
        self.headers = []  # (index, name, is_array)
        for number, content in enumerate(self.lines):
            match = _HEADER.match(content)
            if match:
                self.headers.append((number, match.group(2), match.group(1) == "[["))

    def _key_line(self, start: int, stop: int, key: str) -> int | None:
        pattern = re.compile(rf'^\s*["\']?{re.escape(key)}["\']?\s*=')
        for number in range(start, stop):
            if pattern.match(self.lines[number]):
                return number
        return None

    def _table(self, name: str, occurrence: int = 1, array: bool = False):
        """(header line, end, first child header) of a table and its sub-tables."""
        seen = 0
        for position, (_, header, is_array) in enumerate(self.headers):
            if header == name and is_array == array:
                seen += 1
                if seen == occurrence:
                    return self._extent(position, name, len(self.lines))
        return None

    def _extent(self, position: int, name: str, limit: int):
        """(header line, end, first child header) of the table whose header is
        ``self.headers[position]``, looking no further than line `limit`."""
        number = self.headers[position][0]
        end, child = limit, None
        for later, header, _ in self.headers[position + 1:]:
            if later >= limit:
                break
            if header.startswith(name + "."):
                child = later if child is None else child
                continue
            end = later
            break
        return number, end, end if child is None else child

    def line(self, field_path: str) -> int | None:
        """1-based line of `field_path` (``"model.eps"``, ``"subarea[2].transforms[1]"``)."""
        parts = [(m.group(1), m.group(2)) for m in _PATH_PART.finditer(field_path)]
        if not parts:
            return None
        top, index = parts[0]
        if top in ("model", "parameters", "material"):
            found = self._table(top)
            if found is None:
                return None
            start, _, own_end = found
            if len(parts) > 1:
                key = self._key_line(start + 1, own_end, parts[1][0])
                return (start if key is None else key) + 1
            return start + 1
        if top != "subarea" or index is None:
            found = self._table(top) or self._table(top, array=True)
            return None if found is None else found[0] + 1
        found = self._table("subarea", int(index), array=True)
        if found is None:
            return None
        return self._within("subarea", found, parts[1:]) + 1

    def _within(self, name: str, table, rest) -> int:
        start, end, own_end = table
        if not rest:
            return start
        key, index = rest[0]
        if key == "transforms" and index is not None:
            return self._transform_line(name, start, end, own_end, int(index))
        sub = self._sub_table(f"{name}.{key}", start, end)
        if sub is not None:
            return self._within(f"{name}.{key}", sub, rest[1:])
        found = self._key_line(start + 1, own_end, key)
        if found is None:
            return start
        if len(rest) > 1:  # a key of an inline table on the following lines
            inner = self._key_line(found + 1, own_end, rest[1][0])
            pattern = re.compile(rf"\b{re.escape(rest[1][0])}\s*=")
            if pattern.search(self.lines[found]) or inner is None:
                return found
            return inner
        return found

    def _sub_table(self, name: str, start: int, end: int):
        for position, (number, header, _) in enumerate(self.headers):
            if start < number < end and header == name:
                return self._extent(position, name, end)
        return None

    def _transform_line(self, name, start, end, own_end, index: int) -> int:
        arrays = [number for number, header, is_array in self.headers
                  if start < number < end and is_array and header == f"{name}.transforms"]
        if len(arrays) >= index:
            return arrays[index - 1]
        listed = self._key_line(start + 1, own_end, "transforms")
        if listed is None:
            return start
        pattern = re.compile(rf"\b({_OPS})\s*=")
        seen = 0
        for number in range(listed, own_end):
            for _ in pattern.finditer(self.lines[number]):
                seen += 1
                if seen == index:
                    return number
        return listed

