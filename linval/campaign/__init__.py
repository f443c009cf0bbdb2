"""Batch campaigns: many cases in parallel, on one machine or a Dask cluster, resumable.

    campaign = load_campaign("examples/campaigns/quick.toml")
    result = run_campaign(campaign, "reports/quick", workers=2)
    ResultStore("reports/quick").read_summary()     # a pandas DataFrame, one row per case

A case has one writer and one reader: :mod:`.spec` turns the campaign file into cases,
:mod:`.cases` (the default runner, ``linval.campaign.cases:run_case``) runs them. Between them:
:mod:`.run` (:func:`run_campaign`), :mod:`.local` and :mod:`.dask` (where cases run),
:mod:`.worker` (what a worker does with one case); and the results: :mod:`.store` (the results
store), :mod:`.durable` (atomic writes), :mod:`.histories` (the time-history files),
:mod:`.manifest`, :mod:`.verdict`, :mod:`.progress`.

See ``docs/campaigns.md`` for the file format and the results layout.

The names below are imported on first use: reading a store (:mod:`linval.campaign.store`,
what ``linval report`` does) then imports neither the campaign file's reader, which resolves
aircraft through the JSBSim side's catalogue, nor the executors.
"""

from __future__ import annotations

from linval._lazy import lazy_names

#: Where each public name lives.
_NAMES = {
    "DaskExecutor": "linval.campaign.dask",
    "read_histories": "linval.campaign.histories",
    "LocalExecutor": "linval.campaign.local",
    "RunResult": "linval.campaign.run",
    "run_campaign": "linval.campaign.run",
    "DEFAULT_RUNNER": "linval.campaign.spec",
    "Campaign": "linval.campaign.spec",
    "Case": "linval.campaign.spec",
    "campaign_from_mapping": "linval.campaign.spec",
    "case_id": "linval.campaign.spec",
    "load_campaign": "linval.campaign.spec",
    "ResultStore": "linval.campaign.store",
    "default_workers": "linval.campaign.worker",
}

__all__ = [
    "DEFAULT_RUNNER",
    "Campaign",
    "Case",
    "DaskExecutor",
    "LocalExecutor",
    "ResultStore",
    "RunResult",
    "campaign_from_mapping",
    "case_id",
    "default_workers",
    "load_campaign",
    "read_histories",
    "run_campaign",
]

__getattr__, __dir__ = lazy_names(__name__, _NAMES)
