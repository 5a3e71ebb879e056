# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Load the ART kernels once, on a throw-away experience; compile them in a process of their own.

A process that exits while one of its threads compiles in LLVM can crash in the compiler
(exit -11 or -6 instead of 0; found by stopping a recognizer seconds into a cold compile).
So a cold compile runs in a child (`python -m artplan_ros.core.warm_kernels`), which a stop
simply ends; the node then loads the kernels from numba's cache, which takes under a second.
`is_cached()` tells the two cases apart by a marker (core/jit.py `warm_marker`) written
after a warm-up succeeded.
"""

from __future__ import annotations

import json
import subprocess
import sys


def warm_up(experience_kwargs: dict) -> None:
    """Call every kernel a recognizer needs once (numba's cache, else a compile); mark it."""
    import numpy as np

    from artplan_ros.core import jit
    from artplan_ros.core.experience import Experience

    tmp = Experience(**experience_kwargs)
    tmp.art.backend = 'numba'       # 'auto' would answer these small calls in numpy
    a = np.zeros((8, 8), dtype=np.uint8)
    a[2:4, 2:6] = 1
    b = np.eye(8, dtype=np.uint8)
    for x in (a, a, b, a):
        rec, _ = tmp.recall(x, learn=True)
        tmp.commit(rec.class_id, None, 1, True)
    tmp.recall(b, learn=False)
    jit.mark_warm()


def is_cached() -> bool:
    """Tell whether a warm-up of these kernel sources succeeded here (their cache is filled)."""
    from artplan_ros.core import jit

    marker = jit.warm_marker()
    return marker is not None and marker.exists()


def compile_apart(experience_kwargs: dict) -> subprocess.Popen:
    """Start `warm_up` in a child process (its stderr piped, for the reason of a failure)."""
    return subprocess.Popen(
        [sys.executable, '-m', __name__, json.dumps(experience_kwargs)],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def main(argv: list[str] | None = None) -> int:
    """Warm up with the experience parameters given as one JSON object."""
    args = sys.argv[1:] if argv is None else argv
    warm_up(json.loads(args[0]) if args else {})
    return 0


if __name__ == '__main__':
    sys.exit(main())
