"""Validation: JSBSim and the linear model flown through the same input, and judged.

* :mod:`.model` — the linear model linval validates with, per flight condition
  (:class:`~.model.ConditionModel`: the augmented airframe and engine model, the outputs, the
  lateral block, or the user's own model at linval's trim);
* :mod:`.validator` — :class:`~.validator.Validator`: one case end to end, with the sessions
  and per-condition models kept across cases;
* :mod:`.decompose` — the error split into nonlinearity, model error and integration;
* :mod:`.sweep` — amplitude sweeps and validity limits;
* :mod:`.spectra` — frequency responses estimated from time histories;
* :mod:`.frequency` — frequency-domain validation (Bode, cost J, validity band).

This layer imports :mod:`linval.nonlinear` (lazily: ``import linval.validation.validator``
loads no JSBSim until a case flies), :mod:`linval.linear` and :mod:`linval.judge`; nothing
below it imports it. :mod:`linval.campaign.cases` runs campaign cases through it.
"""
