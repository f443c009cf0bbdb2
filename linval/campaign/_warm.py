"""Imported by the campaign fork server only: warm what every local worker needs first.

The fork server imports this once (``set_forkserver_preload``); the workers forked from it
inherit the imported modules, the aircraft scan and the XML checks of the campaign's aircraft
(``LINVAL_WARM_AIRCRAFT``, set by the local pool, :mod:`linval.campaign.local`, while the
fork server starts), so a worker's first case — and the first case of a worker restarted after
a crash — does not pay them: re-compiling modules where bytecode is not cached, parsing every
aircraft's XML header and the campaign aircraft's own files, a good part of a first case.
"""

from __future__ import annotations

import contextlib
import importlib
import os

from linval.nonlinear.catalogue import find_models, missing_external, resolve

for _module in (
    "linval.nonlinear.engine.model",
    "linval.nonlinear.fly",
    "linval.nonlinear.linearize",
    "linval.nonlinear.trim",
    "linval.nonlinear.engine._lagfit",
    "linval.nonlinear.probe",
    "linval.validation.decompose",
):
    importlib.import_module(_module)

# the BLAS thread controller every validation enters: threadpoolctl's scan of the loaded
# libraries, which a worker's first case pays otherwise; and Parquet's writer and codec, whose
# first histories file is several times slower than the next ones
with contextlib.suppress(Exception):
    import numpy as _np

    from linval._blas import single_thread
    from linval.campaign.histories import histories_file_bytes

    with single_thread():
        pass
    histories_file_bytes(
        {
            "time": _np.zeros(2),
            "values": _np.zeros((1, 2)),
            "names": ["x"],
            "units": [""],
            "source": "",
            "meta": {},
        }
    )

with contextlib.suppress(Exception):  # a failure here is met again, and said, by the case
    find_models()  # the name → model scan (the header of every aircraft XML, cached)
for _name in filter(None, os.environ.get("LINVAL_WARM_AIRCRAFT", "").split(",")):
    # Whatever goes wrong here (a malformed XML raises xml.etree's ParseError) must not stop
    # the fork server, or no worker starts and the healthy cases do not run: the case will
    # say why when it loads the aircraft itself.
    with contextlib.suppress(Exception):
        _info = resolve(_name)
        missing_external(_info.path, _info.based_on)
