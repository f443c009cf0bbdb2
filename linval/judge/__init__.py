"""Judging: is a prediction close enough to its reference? Knows nothing of JSBSim or campaigns.

Everything here takes responses (:class:`~linval.response.Response`), metrics and numbers, and
imports only the pure-data modules below it (never :mod:`linval.nonlinear`,
:mod:`linval.validation` or :mod:`linval.campaign`):

* :mod:`.metrics` — the error metrics of a channel and the quiet floors;
* :mod:`.tolerance` — the rule machinery: a channel's bounds, a manoeuvre's test, a set, and
  how a set resolves for a manoeuvre (:func:`~.tolerance.resolve_tolerance`);
* :mod:`.sets` — the shipped tolerance sets (Part 60's rows, linval's own, the fit sets) and
  user sets from TOML (:func:`~.sets.get_tolerance`);
* :mod:`.modes` — modes estimated from a free response and their judgement;
* :mod:`.compare` — the comparison itself (:func:`~.compare.compare` →
  :class:`~.compare.Comparison`);
* :mod:`.limits` — a validity limit and a small-amplitude slope from per-amplitude results.

A new tolerance rule goes in :mod:`.tolerance`, a new shipped set in :mod:`.sets`.
"""
