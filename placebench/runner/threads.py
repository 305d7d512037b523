"""One thread per trial for the numeric libraries (imports nothing: usable before NumPy loads)."""

from __future__ import annotations

import os

#: OpenMP, BLAS and numexpr thread counts of a trial's process: K trials in parallel on K cores
#: must not start K x cores BLAS/OpenMP threads and fight over the cores (Ray sets the same for
#: its tasks). The libraries read them once, when they load.
SINGLE_THREAD = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
}


def single_thread_environment() -> None:
    """Sets :data:`SINGLE_THREAD` in ``os.environ`` where not already set.

    Takes effect for libraries loaded afterwards in this process and for processes started from it.
    """
    for key, value in SINGLE_THREAD.items():
        os.environ.setdefault(key, value)
