"""A case's time histories on disk, and the plain encoding of its record.

* :func:`write_histories`, :func:`stage_histories` and :func:`read_histories` — one Parquet
  file a case: column ``time`` [s], then one column per signal, the units in the field
  metadata and the source in the file's, LZ4-compressed (:data:`HISTORIES_COMPRESSION`);
  written through :mod:`linval.campaign.durable`, read back as a
  :class:`~linval.response.Response`;
  :func:`histories_payload` is the picklable form a Dask worker sends instead of a file;
* the record encoding the store shares: plain JSON values, canonical JSON (sorted keys, NaN
  kept) and a sorted copy of what was encoded.
"""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from linval.campaign.durable import (
    DamagedStoreError,
    commit,
    short_name,
    stage_bytes,
)

#: Parquet compression of the histories files (see :func:`stage_histories`).
HISTORIES_COMPRESSION = "lz4"


# -- histories -------------------------------------------------------------------------------
def histories_payload(response: Any) -> dict[str, Any]:
    """A picklable, plain form of a :class:`linval.response.Response` (for Dask transfer)."""
    return {
        "time": np.asarray(response.time, dtype=float),
        "values": np.asarray(response.values, dtype=float),
        "names": list(response.names),
        "units": list(response.units),
        "source": str(getattr(response, "source", "")),
        "meta": jsonable(dict(getattr(response, "meta", {}) or {})),
    }


def _float64_array(values: Any) -> pa.Array:
    """A float64 Arrow array over ``values``' own buffer (zero-copy; NaN stays a value).

    ``pa.array(ndarray)`` imports pandas to ask whether the input is a pandas object: 0.3 s
    of every campaign worker's first case, for a library the workers never use.
    """
    a = np.ascontiguousarray(values, dtype=np.float64).ravel()
    return pa.Array.from_buffers(pa.float64(), a.size, [None, pa.py_buffer(a)])


def write_histories(path: Path, payload: Mapping[str, Any]) -> str:
    """Write one case's time histories: column ``time`` [s] then one column per signal.

    Returns
    -------
    str
        SHA-256 of the file written (stored in the case record: ``histories_sha256``).
    """
    tmp, sha = stage_histories(path, payload)
    commit([(tmp, Path(path))])
    return sha


def _histories_table(payload: Mapping[str, Any]) -> pa.Table:
    names, units = payload["names"], payload["units"]
    if len(names) != len(units) or len(names) != len(payload["values"]):
        raise ValueError(
            f"histories: {len(names)} names, {len(units)} units and {len(payload['values'])} rows"
        )
    schema = _histories_schema(
        tuple(map(str, names)),
        tuple(map(str, units)),
        str(payload.get("source", "")),
        json.dumps(payload.get("meta", {}), sort_keys=True, default=str),
    )
    arrays = [_float64_array(payload["time"])] + [_float64_array(row) for row in payload["values"]]
    return pa.Table.from_arrays(arrays, schema=schema)


@functools.lru_cache(maxsize=64)
def _histories_schema(
    names: tuple[str, ...], units: tuple[str, ...], source: str, meta: str
) -> pa.Schema:
    """The schema of a histories file (cached: a campaign's cases share a few; building it
    was a sixth of a case's histories file).

    The columns are declared non-nullable (Parquet "required"): a history has a value at
    every sample (NaN is a value, not a null), and a nullable column makes the writer encode
    a definition level for every value and copy each page once more — a quarter of the
    file's write time (``benchmarks/store.py`` times both: 0.91 → 0.67 ms, CPU min, for a 20 s
    A4 case).
    """
    fields = [pa.field("time", pa.float64(), nullable=False, metadata={"unit": "s"})]
    fields += [
        pa.field(n, pa.float64(), nullable=False, metadata={"unit": u})
        for n, u in zip(names, units, strict=True)
    ]
    return pa.schema(fields, metadata={"linval.source": source, "linval.meta": meta})


def stage_histories(path: Path, payload: Mapping[str, Any]) -> tuple[str, str]:
    """Write one case's histories (as :func:`write_histories`) to a temporary file beside
    ``path``, neither fsynced nor renamed: (temporary path, SHA-256 of its bytes).

    A campaign worker stages its histories so that the case's own time is not spent waiting
    for the disk; the run's parent makes them durable and moves them into place before the
    case's record (:class:`~linval.campaign.store.Committer`). A temporary file left by a killed
    worker or run is removed by :meth:`ResultStore.prepare`.
    """
    # Every column is float64 time-history data: dictionary encoding never pays (pyarrow
    # tries it, then falls back, and the file is bigger and 2.5x slower to write), while
    # byte-stream-split lets the compressor find the slowly varying exponent bytes. LZ4 on
    # byte-stream-split columns is as small as zstd here at half its cost (a 20 s A4 case,
    # 21 columns x 2401 rows: zstd 1.44 ms and 237 kB, LZ4 0.69 ms and 242 kB; before either,
    # 5.2 ms and 364 kB). Column statistics (min/max per page, for filtered reads) are not
    # written: a histories file is read whole (0.11 ms less). The bytes are hashed in memory,
    # not read back from the file.
    data = histories_file_bytes(payload)
    return stage_bytes(path, data), hashlib.sha256(data).hexdigest()


def histories_file_bytes(payload: Mapping[str, Any]) -> pa.Buffer:
    """The bytes of a histories file (see :func:`stage_histories` for its encoding)."""
    sink = pa.BufferOutputStream()
    pq.write_table(
        _histories_table(payload),
        sink,
        compression=HISTORIES_COMPRESSION,
        use_dictionary=False,
        column_encoding="BYTE_STREAM_SPLIT",
        write_statistics=False,
    )
    return sink.getvalue()


def read_parquet(path: str | Path, columns: list[str] | None = None) -> pa.Table:
    """A whole Parquet file (or ``columns`` of it) as a table.

    Through :class:`pyarrow.parquet.ParquetFile`, not ``pq.read_table``: the dataset layer
    that one goes through imports pandas (0.3 s of a ``linval report``, which never uses it).
    """
    with pq.ParquetFile(path) as f:
        return f.read(columns=columns)


def _column_numpy(column: pa.ChunkedArray) -> np.ndarray:
    """A float64 column without nulls as a read-only NumPy view of its buffers (what
    ``to_numpy()`` returns for it, without importing pandas, as pyarrow's ``to_numpy`` does:
    0.2 s of a ``linval report``); any other column through ``to_numpy()``."""
    if column.type != pa.float64() or column.null_count:
        return column.to_numpy()
    parts = [
        np.frombuffer(c.buffers()[1], dtype=np.float64, count=len(c), offset=8 * c.offset)
        for c in column.chunks
    ]
    if len(parts) == 1:
        return parts[0]
    return np.concatenate(parts) if parts else np.empty(0)


def read_histories(path: str | Path):
    """Read a histories file back as a :class:`linval.response.Response`."""
    from linval.response import Response

    try:
        table = read_parquet(path)
    except FileNotFoundError:
        raise DamagedStoreError(Path(path), "missing") from None
    except (OSError, pa.ArrowException) as exc:  # ArrowInvalid: truncated, not Parquet
        raise DamagedStoreError(
            Path(path), f"not a readable Parquet file ({short_name(exc)})"
        ) from None
    names = [f.name for f in table.schema if f.name != "time"]
    units = [(table.schema.field(n).metadata or {}).get(b"unit", b"").decode() for n in names]
    meta = table.schema.metadata or {}
    return Response(
        _column_numpy(table.column("time")),
        np.array([_column_numpy(table.column(n)) for n in names]).reshape(len(names), -1),
        tuple(names),
        tuple(units),
        meta.get(b"linval.source", b"").decode(),
        json.loads(meta.get(b"linval.meta", b"{}").decode() or "{}"),
    )


PLAIN = frozenset((str, float, int, bool, type(None)))


def sorted_copy(v: Any) -> Any:
    """A copy of plain JSON data (:func:`jsonable`'s) with every mapping's keys sorted, as
    ``json.loads(canonical(v))`` returns it."""
    if type(v) is dict:
        return {k: sorted_copy(v[k]) for k in sorted(v)}
    if type(v) is list:
        return [sorted_copy(x) for x in v]
    return v


def jsonable(v: Any) -> Any:
    """Plain JSON types: numpy scalars → Python, tuples → lists, unknown → str."""
    if type(v) in PLAIN:  # the leaves of almost every record: no isinstance chain
        return v
    if type(v) is dict:  # plain values taken as they are, without a call each
        return {
            k if type(k) is str else str(k): x if type(x) in PLAIN else jsonable(x)
            for k, x in v.items()
        }
    if isinstance(v, Mapping):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, complex):
        return {"real": v.real, "imag": v.imag}
    if v is None or isinstance(v, bool | int | float | str):
        return v
    return str(v)


def canonical(obj: Any) -> str:
    """Canonical JSON of plain JSON types: sorted keys, no spaces, NaN kept."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)
