"""Conditions a store has no model for: trimmed and linearised again, their modes estimated
again from the stored histories (a store written by linval ≤ 0.2, before runs stored their
condition models; docs/reports.md).

The only part of the report that needs JSBSim and the aircraft; :mod:`linval.report.pdf`
imports it only when a condition lacks its stored model. The rebuilt model goes through the
payload a run stores (:func:`linval.campaign.cases.condition_payload`), so its pages are
drawn by the same code; its ``k_τ``, ``T_τ`` and mode frequencies are checked against the
summary's (JSBSim's trims are bit-identical: a difference means the aircraft or linval
changed).
"""

from __future__ import annotations

import hashlib
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

from linval.report.stored import (
    REBUILT,
    ConditionGroup,
    estimated_modes,
    num,
    stored_model,
)

#: Relative agreement required between the stored and the rebuilt k_τ, T_τ and mode frequencies
#: (both come from bit-identical trims; a difference means the aircraft or linval changed).
REBUILD_RTOL = 1e-6


def recompute_conditions(
    conditions: Sequence[ConditionGroup],
    store,
    records: Mapping[str, dict],
    manifest: Mapping[str, Any],
) -> list[str]:
    """Rebuild the model, and estimate the modes again, of each of ``conditions`` (those a
    store keeps no model of: :func:`~linval.report.stored.predates_stored_models`).

    Returns the notes: one saying how many conditions were recomputed, then those about
    conditions that could not be rebuilt or disagree with the stored run.
    """
    todo = list(conditions)
    if not todo:
        return []
    os.environ.setdefault("JSBSIM_DEBUG", "0")
    from linval.axes import axis_of
    from linval.campaign.cases import condition_from_case, condition_payload
    from linval.validation.validator import Validator

    notes = [
        f"{len(todo)} condition{'s' if len(todo) != 1 else ''} recomputed: "
        "the store predates stored models"
    ]
    validators: dict[Any, Any] = {}
    changed = changed_aircraft(manifest)
    for cond in todo:
        row = cond.rows[0]
        case = records.get(row["case_id"], {}).get("case") or {
            "aircraft": cond.aircraft,
            "condition": cond.condition,
        }
        dt = case.get("dt")
        v = validators.setdefault(dt, Validator(dt=dt))
        inputs = {r.get("manoeuvre.input") for r in cond.rows} - {None}
        axis = axis_of(inputs)
        try:  # the axis as data: a condition flown with aileron or rudder has a lateral block
            cm = v.prepare(condition_from_case(case), axis=axis)
        except Exception as exc:  # a missing aircraft, a failed trim: say so, keep going
            cond.model_note = f"model not rebuilt: {type(exc).__name__}: {exc}"
            notes.append(f"{cond.label}: {cond.model_note}")
            continue
        payload = condition_payload(cm, v.dt, axis)
        payload["units"] = _json(payload["units"])
        cond.model, cond.model_source = stored_model(payload), REBUILT
        cond.estimates = estimated_modes(cond, cm, store, records)
        why = compare_rebuilt(cond, cm)
        if cond.aircraft in changed:
            why.insert(
                0, f"the {cond.aircraft} files changed since the run ({changed[cond.aircraft]})"
            )
        if why:
            cond.model_note = "rebuilt model differs from the run: " + "; ".join(why)
            notes.append(f"{cond.label}: {cond.model_note}")
    return notes


def _json(v: Any) -> str:
    import json

    return json.dumps(v, sort_keys=True)


def compare_rebuilt(cond: ConditionGroup, cm) -> list[str]:
    """Where the rebuilt ``k_τ``, ``T_τ`` and mode frequencies differ from the summary's."""
    stored = next((r for r in cond.rows if r.get("k_tau") is not None), None)
    if stored is None:
        return []
    why = []
    pairs = [("k_tau", cm.engine.k_tau), ("T_tau", cm.engine.T_tau)]
    pairs += [(f"mode.{m.name.replace(' ', '_')}.wn", m.wn) for m in cm.modes]
    for key, value in pairs:
        s = num(stored.get(key), None)
        if s is None or value is None:
            continue
        if not math.isclose(s, value, rel_tol=REBUILD_RTOL, abs_tol=1e-12):
            why.append(f"{key} {value:.6g} now, {s:.6g} in the run")
    return why


def changed_aircraft(manifest: Mapping[str, Any]) -> dict[str, str]:
    """Aircraft whose files hash differently now than in the run's manifest."""
    from linval.campaign.manifest import hash_directory
    from linval.nonlinear.catalogue import find_aircraft

    out = {}
    for name, info in (manifest.get("aircraft") or {}).items():
        dirs = find_aircraft(name)
        if not dirs or not info.get("sha256"):
            continue
        h = hashlib.sha256()
        for d in dirs:
            h.update(hash_directory(d)["sha256"].encode())
        if h.hexdigest() != info["sha256"]:
            out[name] = f"sha256 {info['sha256'][:12]} → {h.hexdigest()[:12]}"
    return out
