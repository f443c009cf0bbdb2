"""``conditions.parquet``: one row per flight condition of a run, the linear model the report
shows for it (matrices with their names, modes, trim, engine fit), written by the store's
compaction from what the cases' records carry (:class:`ConditionModels`), keyed as the
summary keys its rows (:func:`condition_key`). The report reads it and recomputes nothing."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any

import pyarrow as pa

#: The columns of conditions.parquet: who the row is (``condition_key`` as in the summary,
#: ``aircraft``, ``condition_name``, ``case_id`` of the case whose model it holds, the
#: ``condition`` as canonical JSON), then :func:`linval.campaign.cases.condition_payload`'s
#: fields, in this order and with these types whatever the rows hold (docs/campaigns.md).
_MODE = pa.struct(
    [
        ("name", pa.string()),
        ("wn", pa.float64()),
        ("zeta", pa.float64()),
        ("period", pa.float64()),
        ("t_half", pa.float64()),
        ("t_double", pa.float64()),
        ("eigenvalues_real", pa.list_(pa.float64())),
        ("eigenvalues_imag", pa.list_(pa.float64())),
    ]
)
_MATRIX = pa.list_(pa.list_(pa.float64()))
CONDITION_SCHEMA = pa.schema(
    [
        ("condition_key", pa.string()),
        ("aircraft", pa.string()),
        ("condition_name", pa.string()),
        ("case_id", pa.string()),
        ("condition", pa.string()),
        ("axis", pa.string()),
        ("dt", pa.float64()),
        ("model_name", pa.string()),
        ("states", pa.list_(pa.string())),
        ("inputs", pa.list_(pa.string())),
        ("outputs", pa.list_(pa.string())),
        ("units", pa.string()),
        ("A", _MATRIX),
        ("B", _MATRIX),
        ("C", _MATRIX),
        ("D", _MATRIX),
        ("axes_coupled", pa.bool_()),
        ("axes_note", pa.string()),
        ("trim.V0", pa.float64()),
        ("trim.alpha_e", pa.float64()),
        ("trim.theta_e", pa.float64()),
        ("trim.gamma_e", pa.float64()),
        ("trim.elevator", pa.float64()),
        ("trim.throttle", pa.list_(pa.float64())),
        ("trim.thrust_lbf", pa.list_(pa.float64())),
        ("trim.mass_slug", pa.float64()),
        ("trim.iyy_slugft2", pa.float64()),
        ("trim.mach", pa.float64()),
        ("trim.qbar", pa.float64()),
        ("engine.model", pa.string()),
        ("engine.k_tau", pa.float64()),
        ("engine.T_tau", pa.float64()),
        ("engine.dt", pa.float64()),
        ("engine.fit_percent", pa.float64()),
        ("engine.step", pa.float64()),
        ("engine.adequate", pa.bool_()),
        ("engine.description", pa.string()),
        ("modes", pa.list_(_MODE)),
    ]
)


def condition_key(aircraft: Any, condition: Mapping[str, Any]) -> str:
    """The key of a flight condition of an aircraft (``condition_key`` in summary.parquet
    and conditions.parquet): 16 hex digits of the SHA-256 of its canonical JSON."""
    text = json.dumps([aircraft, dict(condition)], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class ConditionModels:
    """The stored condition models of a pass over records (:meth:`add` each, in case-id
    order), one per condition key: the model of the most states among its cases (a
    condition flown on both axes shows the model with the lateral block), the first case's
    on a tie. Each distinct JSON text is kept once."""

    def __init__(self) -> None:
        self._texts: dict[str, dict[str, tuple[str, Mapping[str, Any]]]] = {}

    def add(self, record: Mapping[str, Any]) -> None:
        text = record.get("condition_model")
        if not isinstance(text, str):
            return
        case = record["case"]
        key = condition_key(case["aircraft"], case["condition"])
        self._texts.setdefault(key, {}).setdefault(text, (record["case_id"], record))

    def rows(self) -> list[dict[str, Any]]:
        """conditions.parquet's rows (:data:`CONDITION_SCHEMA`), sorted by condition key."""
        out = []
        for key in sorted(self._texts):
            best = None
            for text, (cid, rec) in self._texts[key].items():
                try:
                    payload = json.loads(text)
                except ValueError:  # not from linval's runner: nothing the report can show
                    continue
                if not isinstance(payload, dict):
                    continue
                size = len(payload.get("states") or ())
                if best is None or size > best[0] or (size == best[0] and cid < best[1]):
                    best = (size, cid, rec, payload)
            if best is None:
                continue
            _, cid, rec, payload = best
            case = rec["case"]
            row: dict[str, Any] = {
                "condition_key": key,
                "aircraft": str(case["aircraft"]),
                "condition_name": (rec.get("labels") or {}).get("condition_name"),
                "case_id": cid,
                "condition": json.dumps(dict(case["condition"]), sort_keys=True, default=str),
            }
            for f in CONDITION_SCHEMA.names[5:]:
                v = payload.get(f)
                row[f] = json.dumps(v, sort_keys=True) if f == "units" and v is not None else v
            out.append(row)
        return out

    def table(self) -> pa.Table:
        return pa.Table.from_pylist(self.rows(), schema=CONDITION_SCHEMA)
