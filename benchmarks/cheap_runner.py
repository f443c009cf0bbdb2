"""A campaign runner that does almost nothing, to measure the campaign machinery itself.

``runner = "cheap_runner:run_case"`` (``benchmarks/`` on ``PYTHONPATH``): no JSBSim; every case
returns a summary of a few numbers and a small time history, so the results store still writes
one record and one histories file per case, as with real cases.
"""

from __future__ import annotations

import numpy as np

#: Samples in each case's stored time history (a real 20 s case at 1/240 s has 4801).
HISTORY_SAMPLES = 241


def run_case(case, cache):
    from linval.campaign.cases import CaseOutcome
    from linval.response import Response

    amp = float(case["manoeuvre"]["amplitude"])
    t = np.arange(HISTORY_SAMPLES) / 240.0
    values = np.vstack([amp * np.sin(t), amp * np.cos(t), amp * t])
    hist = Response(
        t, values, ("nonlinear.q", "linear.q", "input.eta"), ("rad/s", "rad/s", "rad"), "case"
    )
    cache["n"] = cache.get("n", 0) + 1
    return CaseOutcome(
        "ok", {"pass": True, "q.peak_error": amp, "worker_cases": cache["n"]}, hist, None
    )
