"""Shared start of every benchmark script: import it first (``import _setup``).

Puts the repository root on ``sys.path`` so ``python benchmarks/<name>.py`` runs from
a source checkout without installing, and sets one BLAS thread as the CLI does
(``fem_tether/blas.py``), before numpy is imported.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fem_tether.blas import default_to_one_blas_thread  # noqa: E402

default_to_one_blas_thread()
