#!/usr/bin/env bash
# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0
#
# Applies the automatic fixes for ament lint findings (test/test_flake8.py, test_pep257.py,
# test_copyright.py) to every Python file of the package, its tests, benchmarks and scripts,
# then prints what is left for a person to fix. Re-runnable: a second run changes nothing.
# Only layout changes: import order, quotes, line breaks, docstring layout, headers; the
# test suite must pass unchanged afterwards.
#
#   bash scripts/lint_fix.sh            fix, then report the findings left
#   bash scripts/lint_fix.sh --check    only report the findings (exit 1 if any)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PY="$ROOT/.venv/bin/python"
BIN="$ROOT/.venv/bin"
PATHS=(artplan_ros bench scripts test setup.py)
mapfile -t FILES < <(find "${PATHS[@]}" -name '*.py' -not -path '*/__pycache__/*' -not -path '*/.*' | sort)

if [ "${1:-}" != "--check" ]; then
  # 1. import order as flake8-import-order's google style with ament's settings: no
  #    application-import-names, so the package and the test helpers sort as third party.
  settings=$(mktemp --suffix=.cfg)
  trap 'rm -f "$settings"' EXIT
  cat >"$settings" <<'EOF'
[isort]
py_version = 311
line_length = 99
force_sort_within_sections = true
order_by_type = false
case_sensitive = false
default_section = THIRDPARTY
known_third_party = artplan_ros,artplan_msgs,bench,conftest,ros_helpers,knowledge_helpers,rel_helpers
multi_line_output = 0
EOF
  "$BIN/isort" --settings-file "$settings" --quiet "${FILES[@]}"
  #    dict(a=1) calls as literals (flake8-comprehensions' C408); step 3 re-indents
  "$PY" scripts/lint_fixers.py dicts "${PATHS[@]}"
  # 2. docstring layout and wording that pydocstyle itself suggests (D209, D213, D400, D401, D403)
  "$PY" scripts/lint_fixers.py docstrings "${PATHS[@]}"
  #    a module docstring's summary is now on its second line: argparse descriptions that took
  #    the first line take the first line of the stripped text
  sed -i -e 's/__doc__\.splitlines()\[0\]/__doc__.strip().splitlines()[0]/g' \
         -e 's/__doc__\.split(\(["'"'"']\)\\n\\n\1)\[0\]/__doc__.strip().split(\1\\n\\n\1)[0]/g' "${FILES[@]}"
  # 3. lines over 99 columns and continuation lines (pycodestyle's E1, E3, E501, W391)
  "$BIN/autopep8" --in-place --max-line-length 99 --select E1,E3,E501,W391 "${FILES[@]}"
  "$PY" scripts/lint_fixers.py strings "${PATHS[@]}"
  #    what autopep8 cannot break: black on those statements only (-S keeps the quotes)
  "$PY" scripts/lint_fixers.py black "${PATHS[@]}"
  # 4. single quotes (flake8-quotes' Q000) wherever no escape is needed
  "$BIN/unify" --quote "'" --in-place "${FILES[@]}" || true
  # 5. the copyright header with package.xml's licence
  "$PY" scripts/lint_fixers.py headers "${PATHS[@]}"
fi

# What is left (run as the tests run them).
"$PY" - "${PATHS[@]}" <<'EOF'
import collections
import contextlib
import io
import sys

from ament_flake8.main import main_with_errors
from ament_pep257.main import main as pep257_main

paths = sys.argv[1:]
with open('/dev/null', 'w') as null, contextlib.redirect_stdout(null):
    rc, errors = main_with_errors(argv=paths)
err = io.StringIO()
with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
    pep257_main(argv=paths)
pep = [line for line in err.getvalue().splitlines() if ': D' in line]
for name, found in (('flake8', errors), ('pep257', pep)):
    codes = collections.Counter(line.split(': ')[1].split()[0] for line in found)
    print(f'{name}: {len(found)} findings  ' + ' '.join(f'{c}={n}' for c, n in codes.most_common()))
    for line in found:
        print('  ' + line)
sys.exit(1 if errors or pep else 0)
EOF
