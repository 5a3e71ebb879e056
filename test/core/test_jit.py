# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The kernels' cache folder follows the sources of every kernel module (core/jit.py)."""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess
import sys

from artplan_ros.core import jit

CORE = Path(jit.__file__).parent

#: one small kernel called in a fresh process; prints where numba was told to cache
_CALL = """
import os
import numpy as np
from artplan_ros.core import shadow
out = np.zeros((3, 3), dtype=np.int64)
shadow.ring_levels(np.eye(3, dtype=np.uint8), 2, True, out)
print(os.environ['NUMBA_CACHE_DIR'])
"""


def test_the_digest_changes_with_any_kernel_module_and_only_with_them(tmp_path):
    copy = tmp_path / 'core'
    shutil.copytree(CORE, copy, ignore=shutil.ignore_patterns('__pycache__'))
    first = jit.kernel_sources_digest(copy)
    assert first == jit.kernel_sources_digest(CORE)
    (copy / 'planner.py').write_text((copy / 'planner.py').read_text() + '\n# no kernel\n')
    assert jit.kernel_sources_digest(copy) == first       # not a kernel module
    for name in ('ccs.py', 'shadow.py', 'art.py'):        # a callee's change counts too
        text = (copy / name).read_text()
        (copy / name).write_text(text + '\n# changed\n')
        assert jit.kernel_sources_digest(copy) != first, name
        (copy / name).write_text(text)
    assert jit.kernel_sources_digest(copy) == first


def test_a_kernel_is_cached_in_the_folder_of_these_sources(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'NUMBA_CACHE_DIR'}
    env['XDG_CACHE_HOME'] = str(tmp_path)
    p = subprocess.run([sys.executable, '-c', _CALL], capture_output=True, text=True,
                       timeout=300, env=env)
    assert p.returncode == 0, p.stderr
    folder = tmp_path / 'artplan_ros' / 'numba' / jit.kernel_sources_digest(CORE)
    assert p.stdout.strip() == str(folder)
    assert any(folder.rglob('*ring_levels*.nbi')), sorted(folder.rglob('*'))


def test_a_chosen_numba_cache_dir_is_kept(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / 'chosen'),
               XDG_CACHE_HOME=str(tmp_path / 'xdg'))
    p = subprocess.run([sys.executable, '-c', _CALL], capture_output=True, text=True,
                       timeout=300, env=env)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == str(tmp_path / 'chosen')
    assert not (tmp_path / 'xdg').exists()


def test_the_warm_marker_follows_the_kernel_modules_stamps_and_the_cache_folder(
        tmp_path, monkeypatch):
    copy = tmp_path / 'core'
    shutil.copytree(CORE, copy, ignore=shutil.ignore_patterns('__pycache__'))
    monkeypatch.setenv('NUMBA_CACHE_DIR', str(tmp_path / 'cache'))
    first = jit.warm_marker(copy)
    assert first.parent == tmp_path / 'cache' and first == jit.warm_marker(copy)
    assert jit.warm_marker(CORE) != first                 # another folder: numba's other files
    os.utime(copy / 'planner.py', ns=(1, 1))
    assert jit.warm_marker(copy) == first                 # not a kernel module
    os.utime(copy / 'ccs.py', ns=(1, 1))                  # numba's stamp of a kernel module
    assert jit.warm_marker(copy) != first
    monkeypatch.setenv('NUMBA_CACHE_DIR', str(tmp_path / 'other'))
    assert jit.warm_marker(copy).parent == tmp_path / 'other'
