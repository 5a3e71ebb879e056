# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""ament_pep257 (pydocstyle with ament's convention), as ament_python packages run it."""

from ament_pep257.main import main
import pytest


@pytest.fixture
def pep257_reports_planted_errors(tmp_path, capsys):
    """Prove the check can fail: a docstring without its closing period, in the wrong mood."""
    planted = tmp_path / 'planted.py'
    planted.write_text('"""A module."""\n\n\ndef f():\n    """Returns nothing"""\n')
    rc = main(argv=[str(planted)])
    report = capsys.readouterr().err
    assert rc == 1
    assert 'D400' in report and 'D401' in report, report


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257(pep257_reports_planted_errors, lint_paths):
    rc = main(argv=lint_paths)
    assert rc == 0, 'Found code style errors / warnings'
