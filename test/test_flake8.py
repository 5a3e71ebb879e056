# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""ament_flake8 with ament's own configuration, as ament_python packages run it."""

from ament_flake8.main import main_with_errors
import pytest


@pytest.fixture
def flake8_reports_planted_errors(tmp_path):
    """Prove the check can fail: a file with an unused import and a double-quoted string."""
    planted = tmp_path / 'planted.py'
    planted.write_text('"""A module."""\n\nimport os\n\nNAME = "artplan"\n')
    rc, errors = main_with_errors(argv=[str(planted)])
    assert rc == 1
    assert any(' F401 ' in e for e in errors), errors
    assert any(' Q000 ' in e for e in errors), errors


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8(flake8_reports_planted_errors, lint_paths):
    rc, errors = main_with_errors(argv=lint_paths)
    assert rc == 0, \
        'Found %d code style errors / warnings:\n' % len(errors) + \
        '\n'.join(errors)
