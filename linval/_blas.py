"""One BLAS thread for linval's small matrices, whatever the process was started with.

linval's linear algebra is small (a mode estimate's SVD is about 8000 × 24, a model 6 × 6), and
a multi-threaded OpenBLAS spins its threads for it: on a 2-core machine with other work running
that made the SVD many times slower, and a whole ``linval validate`` several times
(docs/performance.md). Campaign workers already start with ``OPENBLAS_NUM_THREADS=1``; this
limits the threads around linval's own calls only (threadpoolctl), so that a user's process
keeps its own setting elsewhere.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

_CONTROLLER = None


@contextlib.contextmanager
def single_thread() -> Iterator[None]:
    """Run the block with one BLAS thread (a no-op when threadpoolctl is missing)."""
    global _CONTROLLER
    if _CONTROLLER is None:
        try:
            from threadpoolctl import ThreadpoolController
        except ImportError:  # pragma: no cover - a declared dependency
            yield
            return
        _CONTROLLER = ThreadpoolController()
    with _CONTROLLER.limit(limits=1, user_api="blas"):
        yield
