# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
What a program's start need not pay for: imports, threads (only the standard library here).

numba imports `coverage`, when it is installed (pytest-cov brings it into this venv), only
to report the lines it compiles to a coverage measurement that is running
(numba.misc.coverage_support): 0.05-0.07 s of CPU on the path of every program that loads
the ART kernels (the CLI, the recognizer). A measurement imports coverage before the
program's own code runs (`coverage run`, or coverage's start-up hook for subprocesses), so
a program that starts without it loaded has no measurement to report to.

OpenBLAS (numpy's and scipy's BLAS) starts a worker thread per core when it is loaded,
and the workers spin waiting for work before they sleep: 20-30 ms of CPU per process
that imports numpy, 0.25 s over the in-process experiment's processes, on the two cores
every node and the experiment share. Nothing here multiplies matrices big enough for
BLAS to split them (the ART and CCS kernels are numba loops), so one BLAS thread
gives the same numbers without the spinning (one_blas_thread).
"""

from __future__ import annotations

import os
import sys

#: the variables OpenBLAS reads its thread count from, in its order (a user's choice stays)
BLAS_THREAD_VARS = ('OPENBLAS_NUM_THREADS', 'GOTO_NUM_THREADS', 'OMP_NUM_THREADS')


def skip_idle_coverage() -> bool:
    """
    Let a later `import coverage` fail unless a coverage measurement has loaded it already.

    numba then treats coverage as not installed, as it does where it is not. Returns
    True when the import was turned off. Called by a program's main, before numba.
    """
    if 'coverage' in sys.modules:
        return False
    sys.modules['coverage'] = None      # the import system's "not importable" entry
    return True


def one_blas_thread() -> bool:
    """
    Let OpenBLAS start no worker threads in this process and the processes it starts.

    Sets OPENBLAS_NUM_THREADS=1 unless a thread count is set already (BLAS_THREAD_VARS)
    or numpy is loaded (OpenBLAS read the environment then). Returns True when it set
    it. Called by a program's start (cli.main, the node programs, bringup), before numpy.
    """
    if 'numpy' in sys.modules or any(os.environ.get(v) for v in BLAS_THREAD_VARS):
        return False
    os.environ['OPENBLAS_NUM_THREADS'] = '1'
    return True
