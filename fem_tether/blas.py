"""One BLAS thread by default: the policy in one place.

fem-tether's dense matrices are small (tens to a few hundred rows): BLAS threads only
add overhead, and on a loaded 2-core machine they made matrix products ~100x slower
(measured). The setting must be made before numpy is first imported; this module
imports nothing heavy, so entry points (CLI, tests, benchmarks) call it first.
"""

from __future__ import annotations

import os

#: Environment variables that set the thread count of the BLAS builds numpy may use.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def default_to_one_blas_thread() -> None:
    """Set each BLAS thread variable to 1 unless the user set it (a user's value wins)."""
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
