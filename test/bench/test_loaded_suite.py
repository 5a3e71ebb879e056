# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""bench.loaded_suite reads pytest's summary: the failed tests' whole ids (no timing here)."""

from __future__ import annotations

from bench.loaded_suite import failed_tests, summary_line

OUTPUT = """\
test/a.py .F                                                              [100%]
=========================== short test summary info ============================
FAILED test/reliability/test_recovery.py::test_x[recognizer-waiting for the recognizer to] \
- AssertionError: timed out waiting for 3 episodes
ERROR test/b.py::test_y - RuntimeError: boom
XFAIL test/c.py::test_z - expected
============= 1 failed, 715 passed, 1 error, 2 xfailed in 399.42s ==============
"""


def test_failed_ids_keep_their_parameters_with_spaces():
    assert failed_tests(OUTPUT) == [
        'test/reliability/test_recovery.py::test_x[recognizer-waiting for the recognizer to]',
        'test/b.py::test_y']
    assert summary_line(OUTPUT) == '1 failed, 715 passed, 1 error, 2 xfailed in 399.42s'
    assert failed_tests('all passed\n') == []
