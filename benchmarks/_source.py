"""``--source DIR`` of the study benchmarks: which crashlab they import (imported first).

A folder holding another crashlab package (the code before a change, e.g. from ``git archive
<commit> crashlab``) goes to the front of ``sys.path``, and of ``PYTHONPATH`` for the Dask
workers, which are fresh interpreters; without it, this repository's crashlab.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _source(argv: list[str]) -> Path | None:
    if "--source" in argv:
        return Path(argv[argv.index("--source") + 1]).resolve()
    return None


SOURCE = _source(sys.argv)
sys.path.insert(0, str(SOURCE or ROOT))
if SOURCE is not None:
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(SOURCE), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
