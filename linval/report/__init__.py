"""Reports: PNG figures and the PDF validation report (the only place that draws).

    from linval.report import case_figure, write_report
    case_figure(validator.validate(condition, manoeuvre), "case.png")
    write_report("reports/quick")            # reports/quick/report.pdf

Figures use :class:`matplotlib.figure.Figure` on the Agg canvas inside a fixed style context:
no pyplot state, nothing global changed. See ``docs/reports.md``.
"""

from linval.report.figures.campaign import LimitEntry, campaign_figure
from linval.report.figures.case import CaseView, case_figure, case_view, case_view_from_store
from linval.report.figures.poles import PoleSet, pole_map_figure, pole_set
from linval.report.figures.sweep import AmplitudeSeries, amplitude_figure, series_from_sweep
from linval.report.pdf import Report, write_report

__all__ = [
    "AmplitudeSeries",
    "CaseView",
    "LimitEntry",
    "PoleSet",
    "Report",
    "amplitude_figure",
    "campaign_figure",
    "case_figure",
    "case_view",
    "case_view_from_store",
    "pole_map_figure",
    "pole_set",
    "series_from_sweep",
    "write_report",
]
