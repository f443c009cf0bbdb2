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
"""

from linval.campaign.dask import DaskExecutor
from linval.campaign.histories import read_histories
from linval.campaign.local import LocalExecutor
from linval.campaign.run import RunResult, run_campaign
from linval.campaign.spec import (
    DEFAULT_RUNNER,
    Campaign,
    Case,
    campaign_from_mapping,
    case_id,
    load_campaign,
)
from linval.campaign.store import ResultStore
from linval.campaign.worker import default_workers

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
