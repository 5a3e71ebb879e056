# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Imports a program's start need not pay for (only the standard library here).

numba imports `coverage`, when it is installed (pytest-cov brings it into this venv), only
to report the lines it compiles to a coverage measurement that is running
(numba.misc.coverage_support): 0.05-0.07 s of CPU on the path of every program that loads
the ART kernels (the CLI, the recognizer). A measurement imports coverage before the
program's own code runs (`coverage run`, or coverage's start-up hook for subprocesses), so
a program that starts without it loaded has no measurement to report to.
"""

from __future__ import annotations

import sys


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
