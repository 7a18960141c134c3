"""Test-session settings shared by all test files."""

from __future__ import annotations

import os

# Same as the CLI (fem_tether/cli.py): one BLAS thread for our small dense matrices;
# must be set before numpy is imported by any test module.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
