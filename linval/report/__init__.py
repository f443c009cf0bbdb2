"""Reports: PNG figures and the PDF validation report (the only place that draws).

    from linval.report import case_figure, write_report
    case_figure(validator.validate(condition, manoeuvre), "case.png")
    write_report("reports/quick")            # reports/quick/report.pdf

Figures use :class:`matplotlib.figure.Figure` on the Agg canvas inside a fixed style context:
no pyplot state, nothing global changed. See ``docs/reports.md``.

The names below are imported on first use, so that :mod:`linval.report.text` (console text,
which every command imports) does not pull in matplotlib.
"""

from linval._lazy import lazy_names

_WHERE = {
    "LimitEntry": "linval.report.figures.campaign",
    "campaign_figure": "linval.report.figures.campaign",
    "CaseView": "linval.report.figures.case",
    "case_figure": "linval.report.figures.case",
    "case_view": "linval.report.figures.case",
    "case_view_from_store": "linval.report.figures.case",
    "PoleSet": "linval.report.figures.poles",
    "pole_map_figure": "linval.report.figures.poles",
    "pole_set": "linval.report.figures.poles",
    "AmplitudeSeries": "linval.report.figures.sweep",
    "amplitude_figure": "linval.report.figures.sweep",
    "series_from_sweep": "linval.report.figures.sweep",
    "Report": "linval.report.pdf",
    "write_report": "linval.report.pdf",
}

__all__ = sorted(_WHERE)

__getattr__, __dir__ = lazy_names(__name__, _WHERE)
