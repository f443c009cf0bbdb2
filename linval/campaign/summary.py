"""``summary.parquet``'s rows and tables: one flat row per case from its record
(:func:`summary_row`), and the Arrow table of many rows with one type per column whatever the
rows hold (:func:`rows_to_table`, :class:`RowShapes`), written in groups (:func:`batched`)."""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import pyarrow as pa

from linval.campaign.conditions import condition_key


# -- rows and tables -------------------------------------------------------------------------
def summary_row(record: Mapping[str, Any]) -> dict[str, Any]:
    """Flatten one record into a summary row: case id, axes, status, error, metrics."""
    case = record["case"]
    labels = record.get("labels", {})
    row: dict[str, Any] = {
        "case_id": record["case_id"],
        "kind": case["kind"],
        "aircraft": case["aircraft"],
        "condition_name": labels.get("condition_name"),
        "manoeuvre_name": labels.get("manoeuvre_name"),
        "tolerance_name": labels.get("tolerance_name"),
    }
    for section in ("condition", "manoeuvre"):
        for key, value in case[section].items():
            row[f"{section}.{key}"] = value
    row["duration"] = case["duration"]
    row["dt"] = case["dt"]
    tol = case["tolerance"]
    row["tolerance"] = tol if isinstance(tol, str) else json.dumps(tol, sort_keys=True)
    row["sweep"] = None if case.get("sweep") is None else json.dumps(case["sweep"], sort_keys=True)
    row["status"] = record["status"]
    row["error"] = record.get("error")
    row["histories"] = record.get("histories")
    for key in sorted(record.get("summary", {})):
        name = key if key not in row else f"summary.{key}"
        row[name] = record["summary"][key]
    if "condition_key" not in row:  # last: the columns before it are those of linval 0.2
        row["condition_key"] = condition_key(case["aircraft"], case["condition"])
    return row


def rows_to_table(rows: list[dict[str, Any]], schema: pa.Schema | None = None) -> pa.Table:
    """Build a table whose column types depend only on the values (deterministic).

    Columns keep first-seen order over the rows; a column of booleans (with gaps) is boolean,
    of integers int64, of numbers float64, anything else text (JSON for non-strings); a column
    with no values is text. With ``schema`` given, rows are laid out in it.
    """
    if schema is None:
        shapes = RowShapes()
        for r in rows:
            shapes.add(r)
        schema = shapes.schema()
    names = tuple(schema.names)
    if rows and all(tuple(r) == names for r in rows):
        # the usual case, every row with the schema's keys in its order: transpose at once
        columns: Iterable[Sequence[Any]] = zip(*(tuple(r.values()) for r in rows), strict=True)
    else:
        columns = ([r.get(n) for r in rows] for n in names)
    arrays = [_column(list(values), f.type) for values, f in zip(columns, schema, strict=True)]
    return pa.Table.from_arrays(arrays, schema=schema)


class RowShapes:
    """The column types of rows seen one at a time (:func:`rows_to_table`'s rules).

    A column's type depends only on the Python types of its values, so each row is reduced to
    its shape, its keys and their value types (two tuples built in C), and only the distinct
    shapes, a handful in a campaign, are looked at value by value (typing every value was 6 ms
    of a 160-case A4 compaction).
    """

    def __init__(self) -> None:
        self._seen: dict[tuple[tuple[str, ...], tuple[type, ...]], None] = {}

    def add(self, row: Mapping[str, Any]) -> None:
        self._seen[(tuple(row), tuple(map(type, row.values())))] = None

    def schema(self) -> pa.Schema:
        """Columns in first-seen order over the rows added, each typed by its values."""
        kinds: dict[str, set[str]] = {}
        for keys, types in self._seen:  # in first-seen order: the keys' first-seen order
            for key, typ in zip(keys, types, strict=True):
                kinds.setdefault(key, set()).add(_type_kind(typ))
        return pa.schema([pa.field(k, _arrow_type(v)) for k, v in kinds.items()])


def _column(values: list[Any], typ: pa.DataType) -> pa.Array:
    """One column of :func:`rows_to_table`: numbers as float64, non-strings of a text column
    as JSON, the rest as they are (one conversion per column type, not per value)."""
    if typ == pa.float64():
        if not set(map(type, values)) <= _FLOAT_OR_NONE:  # ints (and subclasses) made floats
            values = [None if v is None else float(v) for v in values]
    elif typ == pa.string():
        values = [v if v is None or type(v) is str else _as_text(v) for v in values]
    return pa.array(values, type=typ)


_FLOAT_OR_NONE = frozenset((float, type(None)))
_KINDS = {type(None): "none", bool: "bool", int: "int", float: "float", str: "text"}


def _type_kind(typ: type) -> str:
    kind = _KINDS.get(typ)  # the plain JSON types of a parsed record: one lookup
    if kind is not None:
        return kind
    if issubclass(typ, bool):
        return "bool"
    if issubclass(typ, int):
        return "int"
    if issubclass(typ, float):
        return "float"
    return "text"


def _arrow_type(kinds: set[str]) -> pa.DataType:
    present = kinds - {"none"}
    if present == {"bool"}:
        return pa.bool_()
    if present == {"int"}:
        return pa.int64()
    if present and present <= {"int", "float"}:
        return pa.float64()
    return pa.string()


def _as_text(v: Any) -> str:
    """A value of a text column that is not a string, as JSON (``str`` subclasses included)."""
    return v if isinstance(v, str) else json.dumps(v, sort_keys=True, default=str)


def batched(it: Iterable[Any], n: int) -> Iterator[list[Any]]:
    chunk: list[Any] = []
    for x in it:
        chunk.append(x)
        if len(chunk) == n:
            yield chunk
            chunk = []
    if chunk:
        yield chunk
