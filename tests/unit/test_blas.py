"""linval limits BLAS to one thread around its own small linear algebra (linval._blas)."""

import numpy as np
from threadpoolctl import threadpool_info

from linval._blas import single_thread


def _blas_threads():
    return {p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"}


def test_single_thread_limits_blas_and_restores_it():
    np.linalg.svd(np.ones((4, 3)))  # make sure numpy's BLAS is loaded
    before = _blas_threads()
    with single_thread():
        assert _blas_threads() == {1}
    assert _blas_threads() == before
