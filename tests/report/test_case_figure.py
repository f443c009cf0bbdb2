"""The case figure (linval.report.figures.case): labels off the data, the tolerance band only
over the window the rule judges."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg

from linval.report.figures.case import CaseView, ChannelView, case_figure, case_view_from_store
from linval.response import Response
from linval.units import DEG


def _view(window=None, rule="part60 2.c.1: airspeed ±3 kt (record from 5 s before ...)"):
    t = np.arange(0.0, 20.0, 0.05)
    y = np.sin(t)
    chans = []
    for name, unit, err in (
        ("q", "rad/s", 0.5 * DEG * np.exp(-((t - 19.0) ** 2))),  # peaks at the right-hand end
        ("theta", "rad", 0.5 * DEG * np.sin(t / 3.0)),
        ("u", "ft/s", 1.0 * np.ones_like(t)),
    ):
        chans.append(
            ChannelView(
                name,
                unit,
                y,
                y + err,
                1.0 * DEG if unit != "ft/s" else 2.0,
                "±1",
                True,
                0.5,
                rule,
                "",
                window,
            )
        )
    chans.append(ChannelView("h", "ft", y, y + 0.1, None, "not judged", None))
    return CaseView("A4 — test", t, tuple(chans), (("eta", "rad", 0.01 * (t > 1)),), True)


def _drawn(view):
    fig = case_figure(view)
    FigureCanvasAgg(fig).draw()
    return fig


def test_rule_labels_sit_off_every_panel_and_off_the_titles():
    """The rule / "not judged" words are in the margin above each channel's panels, never
    inside an axes (where they covered the error trace at its peak)."""
    fig = _drawn(_view())
    r = fig.canvas.get_renderer()
    frames = [ax.get_window_extent(r) for ax in fig.axes]
    labels = [
        t
        for ax in fig.axes
        for t in ax.texts
        if "part60" in t.get_text() or "not judged" in t.get_text()
    ]
    assert len(labels) == 4  # one per channel: three rules and one "not judged"
    for t in labels:
        box = t.get_window_extent(r)
        assert not any(box.overlaps(f) for f in frames), t.get_text()
    for ax in fig.axes:
        title = ax.title.get_window_extent(r) if ax.get_title(loc="left") else None
        for t in ax.texts:
            if title is not None:
                assert not title.overlaps(t.get_window_extent(r)), t.get_text()
    assert all(t.get_position()[1] >= 1.0 for ax in fig.axes for t in ax.texts)


def _band_extent(fig):
    bands = [p for ax in fig.axes for p in ax.patches if p.get_gid() == "band"]
    return [(p.get_x(), p.get_x() + p.get_width()) for p in bands]


def test_band_is_shaded_over_the_judged_window_only():
    ext = _band_extent(_drawn(_view(window=(-4.0, 12.0))))
    assert len(ext) == 3
    np.testing.assert_allclose(ext, [(0.0, 12.0)] * 3)  # the window clipped to the record
    whole = _band_extent(_drawn(_view(window=None)))
    np.testing.assert_allclose(whole, [(0.0, 19.95)] * 3)  # a rule judging the whole record


def test_stored_view_carries_the_record_window_of_the_flight():
    """A stored throttle step judged by part60 2.c.1: the record window runs from 5 s before
    the step (at 1 s) to 15 s after it is complete (a step is complete when it is applied),
    as the run resolved it; channels 2.c.1 does not window are judged over the whole record."""
    t = np.arange(0.0, 20.0, 0.02)
    step = 0.05 * (t >= 1.0)
    h = Response(
        t,
        np.array([np.sin(t), np.sin(t) + 1.0, np.cos(t), np.cos(t) + 0.5 * DEG, step]),
        ("nonlinear.u", "linear.u", "nonlinear.q", "linear.q", "input.epsilon"),
        ("ft/s", "ft/s", "rad/s", "rad/s", "1"),
        "case",
    )
    row = {
        "case_id": "x",
        "status": "ok",
        "pass": True,
        "aircraft": "A4",
        "tolerance": "part60",
        "manoeuvre.input": "epsilon",
        "manoeuvre.shape": "step",
        "manoeuvre.amplitude": 0.05,
        "manoeuvre.start": 1.0,
        "u.pass": True,
        "u.margin": 0.1,
        "u.rule": "part60 2.c.1: airspeed",
        "u.allowed_value": 3.0,
        "q.pass": True,
        "q.margin": 0.1,
        "q.rule": "linval (own): q",
        "q.allowed_value": 2 * DEG,
    }
    view = case_view_from_store(h, row)
    by = {c.name: c for c in view.channels}
    np.testing.assert_allclose(by["u"].window, (1.0 - 5.0, 1.0 + 15.0))
    assert by["q"].window is None
    ext = _band_extent(_drawn(view))
    np.testing.assert_allclose(sorted(ext), sorted([(0.0, 16.0), (0.0, t[-1])]))
