"""What storing a campaign's results costs: the histories file, the summary, the compaction.

    .venv/bin/python benchmarks/store.py            # 160 copies of one A4 case, 21 repeats
    .venv/bin/python benchmarks/store.py --quick    # 20 copies, 3 repeats (CI smoke)

One real case (A4, M0.7, 15000 ft, a 0.5° elevator doublet, 20 s: the throughput cases of
``campaign.py``) is flown once through the campaign runner; its histories and its record are
then stored under ``--cases`` case ids in a temporary results directory. Timed interleaved
(CPU and wall minima, as every script here):

* the histories file as linval writes it (LZ4, byte-stream-split, no statistics), its SHA-256,
  and the encodings it was chosen over (snappy, no compression, zstd), with their sizes;
* the summary file of the ``--cases`` records, snappy (linval's) against zstd;
* the compaction a run does at its end (``known``: the records it holds) against compacting the
  same records read back from the disk (what ``compact`` on its own does).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench import interleaved, print_machine, table, write_json

CASE = {
    "aircraft": "A4",
    "condition": {"altitude_ft": 15000, "mach": 0.7},
    "duration": 20.0,
    "dt": None,
    "kind": "validate",
    "tolerance": "part60",
    "manoeuvre": {
        "input": "eta",
        "shape": "doublet",
        "start": 1.0,
        "width": 1.0,
        "amplitude": 0.008726646259971648,
    },
}
LINVALS = "LZ4, byte-stream-split (linval's)"
NULLABLE = "the same, nullable columns (before)"


def one_case(tmp: Path) -> tuple[dict, dict]:
    """(histories payload, record) of one real A4 case."""
    from linval.campaign import histories as store
    from linval.campaign.worker import execute_case

    held: dict = {}
    real = store.histories_file_bytes

    def keep(payload):
        held["payload"] = payload
        return real(payload)

    store.histories_file_bytes = keep
    try:
        rec = execute_case("0" * 16, CASE, "linval.campaign.cases:run_case", str(tmp))
    finally:
        store.histories_file_bytes = real
    assert rec["status"] == "ok", rec.get("error")
    return held["payload"], rec


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=160, help="records compacted")
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--quick", action="store_true", help="20 cases, 3 repeats")
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = ap.parse_args(argv)
    if args.quick:
        args.cases, args.repeats = 20, 3
    print_machine()

    import pyarrow as pa
    import pyarrow.parquet as pq

    from linval.campaign import durable, histories
    from linval.campaign.store import ResultStore
    from linval.campaign.summary import rows_to_table, summary_row

    with tempfile.TemporaryDirectory(prefix="linval-store-") as d:
        tmp = Path(d)
        payload, rec = one_case(tmp)
        table_ = histories._histories_table(payload)
        plain = dict(use_dictionary=False, write_statistics=False)
        encodings = {
            LINVALS: dict(compression="lz4", column_encoding="BYTE_STREAM_SPLIT"),
            "snappy, byte-stream-split": dict(
                compression="snappy", column_encoding="BYTE_STREAM_SPLIT"
            ),
            "no compression, byte-stream-split": dict(
                compression="none", column_encoding="BYTE_STREAM_SPLIT"
            ),
            "no compression, plain": dict(compression="none"),
            "zstd, byte-stream-split": dict(
                compression="zstd", column_encoding="BYTE_STREAM_SPLIT"
            ),
        }
        sizes: dict[str, int] = {}

        def writer(opts: dict, name: str):
            def write():
                sink = pa.BufferOutputStream()
                pq.write_table(table_, sink, **plain, **opts)
                sizes[name] = sink.getvalue().size

            return write

        data = histories.histories_file_bytes(payload)
        variants = {name: writer(opts, name) for name, opts in encodings.items()}
        # before session 8 the columns were nullable: a definition level per value, and every
        # page copied once more
        nullable = pa.Table.from_arrays(
            table_.columns,
            schema=pa.schema(
                [f.with_nullable(True) for f in table_.schema], metadata=table_.schema.metadata
            ),
        )

        def nullable_write():
            sink = pa.BufferOutputStream()
            pq.write_table(nullable, sink, **plain, **encodings[LINVALS])
            sizes[NULLABLE] = sink.getvalue().size

        variants[NULLABLE] = nullable_write
        variants["the file as linval writes it (table, bytes)"] = lambda: (
            histories.histories_file_bytes(payload)
        )
        variants["its SHA-256"] = lambda: hashlib.sha256(data).hexdigest()
        hist = interleaved(variants, args.repeats)
        print(
            f"\nthe histories file of one 20 s A4 case ({table_.num_columns} columns x "
            f"{table_.num_rows} rows), {args.repeats} interleaved repeats"
        )
        rows = [
            (f"{name} {sizes[name] / 1e3:.0f} kB" if name in sizes else name, t, None)
            for name, t in hist.items()
        ]
        print(table(rows, ratio_label=""))

        # the records of --cases cases, stored as a run stores them
        s = ResultStore(tmp / "out")
        s.prepare()
        rec = {
            **rec,
            "case": CASE,
            "labels": {"condition_name": "cruise", "manoeuvre_name": "doublet"},
        }
        rec.pop("histories_tmp", None)
        rec["histories"] = None
        held: dict[str, dict] = {}
        ids = []
        for i in range(args.cases):
            cid = f"{i:016x}"
            ids.append(cid)
            one = json.loads(json.dumps({**rec, "case_id": cid}))
            one["summary"] = {
                k: (v * (1 + i * 1e-3) if isinstance(v, float) else v)
                for k, v in one["summary"].items()
            }
            durable.commit(s.stage_record(one, held))
        summary = rows_to_table([summary_row(r) for r in held.values()])
        text = [f.name for f in summary.schema if pa.types.is_string(f.type)]
        sizes.clear()

        def summary_writer(codec: str):
            def write():
                sink = pa.BufferOutputStream()
                with pq.ParquetWriter(
                    sink, summary.schema, compression=codec, use_dictionary=text
                ) as w:
                    w.write_table(summary)
                sizes[codec] = sink.getvalue().size

            return write

        comp = interleaved(
            {
                "summary file, snappy (linval's)": summary_writer("snappy"),
                "summary file, zstd": summary_writer("zstd"),
                "compaction from the records held (a run's end)": lambda: s.compact(
                    ids, records=[], verify=False, known=held
                ),
                "compaction reading the records back": lambda: s.compact(
                    ids, records=[], verify=False
                ),
            },
            args.repeats,
        )
        print(
            f"\n{args.cases} records ({summary.num_columns} summary columns), "
            f"{args.repeats} interleaved repeats"
        )
        names = {"summary file, snappy (linval's)": "snappy", "summary file, zstd": "zstd"}
        rows = [
            (f"{name} {sizes[names[name]] / 1e3:.0f} kB" if name in names else name, t, None)
            for name, t in comp.items()
        ]
        print(table(rows, ratio_label=""))
        held_ms = comp["compaction from the records held (a run's end)"]["wall_min"] * 1e3
        disk_ms = comp["compaction reading the records back"]["wall_min"] * 1e3
        print(
            f"reading the records back costs the compaction {disk_ms - held_ms:.1f} ms "
            f"({disk_ms:.1f} against {held_ms:.1f} ms)"
        )
    write_json(
        args.json,
        {
            "histories": hist,
            "compaction": comp,
            "histories_columns": table_.num_columns,
            "cases": args.cases,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
