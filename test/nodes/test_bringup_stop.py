# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""bringup's stop of a child that ignores SIGTERM: its stacks are dumped, then it is killed."""

from __future__ import annotations

import os
import signal
import sys
import time

STUCK = ('import faulthandler, signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); '
         "faulthandler.register(signal.SIGUSR1, all_threads=True); print('ready', flush=True); "
         'time.sleep(120)')


def test_a_child_that_does_not_stop_leaves_its_stacks_and_is_killed(tmp_path, capsys):
    from artplan_ros.nodes.bringup import Child, stop_all

    child = Child('stuck', [sys.executable, '-c', STUCK], dict(os.environ), tmp_path)
    child.start()
    log = tmp_path / 'stuck.log'
    deadline = time.monotonic() + 60
    while 'ready' not in log.read_text() and time.monotonic() < deadline:
        time.sleep(0.05)
    try:
        assert stop_all([child], 1.0, signal.SIGTERM) == 'killed'
    finally:
        if child.proc.poll() is None:
            child.proc.kill()
            child.proc.wait()
    assert child.proc.returncode == -signal.SIGKILL
    assert "node 'stuck' did not stop within 1.0 s; killing it" in capsys.readouterr().err
    text = log.read_text()
    assert 'File "<string>", line 1' in text, text      # faulthandler's dump of the stuck thread
