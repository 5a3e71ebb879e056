# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The graph's Fast DDS discovery profile: bringup hands it to its children, Fast DDS applies it.

config/fastdds_discovery.xml asks for 30 initial participant announcements 100 ms apart (the
default is 5, then one every 3 s). The second test listens, as a real UDP socket, on the
discovery port of a participant id nobody holds, to which a localhost participant sends its
announcements (its initial peers), and counts what a real rclpy node sends there.
"""

from __future__ import annotations

import os
from pathlib import Path
import socket
import subprocess
import sys
import time

import pytest

NODE = ('import rclpy, time; from rclpy.signals import SignalHandlerOptions as S; '
        'rclpy.init(signal_handler_options=S.NO); n = rclpy.create_node("announcer"); '
        'print("node up", flush=True); time.sleep(60)')     # SIGTERM ends it


def _children(argv: list[str]):
    from artplan_ros.nodes import bringup

    args, ros_args = bringup.parse_args(argv)
    try:
        return bringup.build_children(args, ros_args)
    finally:
        for f in bringup._TEMP_FILES:
            f.unlink(missing_ok=True)


def test_bringup_gives_every_child_the_profile_and_keeps_a_users_own(monkeypatch, tmp_path):
    from artplan_ros.nodes.bringup import PROFILES_ENV
    from ros_helpers import SMOKE

    monkeypatch.delenv(PROFILES_ENV, raising=False)
    argv = [f'scenario_file:={SMOKE}', '--live', '--live-process', '--record', '--bag-dir',
            str(tmp_path)]
    children = _children(argv)
    assert {c.name for c in children} >= {'world', 'vision', 'planner', 'recognizer', 'live',
                                          'recorder'}
    # without --live-process the live node is composed into the world's process (same env)
    composed = {c.name: c for c in _children([a for a in argv if a != '--live-process'])}
    assert 'live' not in composed and '--compose' in composed['world'].argv, composed['world'].argv
    profiles = {c.env.get(PROFILES_ENV) for c in children}
    assert len(profiles) == 1
    profile = Path(profiles.pop())
    assert profile.name == 'fastdds_discovery.xml' and profile.is_file()
    assert '<count>30</count>' in profile.read_text(encoding='utf-8')
    assert PROFILES_ENV not in os.environ                   # bringup's own process unchanged

    mine = tmp_path / 'mine.xml'
    monkeypatch.setenv(PROFILES_ENV, str(mine))
    assert {c.env[PROFILES_ENV] for c in _children(argv)} == {str(mine)}


def test_the_profile_is_installed_in_share():
    from artplan_ros.share import package_share

    share = package_share()
    if share is None:
        pytest.skip('artplan_ros is not installed (no ament index entry)')
    assert (share / 'config' / 'fastdds_discovery.xml').is_file()


def _announcements(profile: Path | None, window: float) -> tuple[int, str]:
    """
    Count the RTPS datagrams a fresh node sends to an unheld participant's port in `window` s.

    The window starts at the first datagram; returns (count, the node's output).
    """
    from artplan_ros.nodes.bringup import PROFILES_ENV
    from ros_helpers import lease_domain, REPO, ros_environment

    domain, handle = lease_domain()
    try:
        env = ros_environment(domain)
        env.pop(PROFILES_ENV, None)
        if profile is not None:
            env[PROFILES_ENV] = str(profile)
        # RTPS 9.6.1.1: metatraffic unicast port = 7400 + 250 * domain + 10 + 2 * participant id;
        # id 20 is one of the 32 that rmw_fastrtps' localhost discovery sends to
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            sock.bind(('127.0.0.1', 7400 + 250 * domain + 10 + 2 * 20))
            sock.settimeout(0.2)
            proc = subprocess.Popen([sys.executable, '-c', NODE], env=env, cwd=REPO,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, start_new_session=True)
            try:
                count, first = 0, None
                deadline = time.monotonic() + 60
                while time.monotonic() < (deadline if first is None else first + window):
                    try:
                        data = sock.recv(65536)
                    except socket.timeout:
                        continue
                    if data[:4] == b'RTPS':
                        count += 1
                        first = time.monotonic() if first is None else first
            finally:
                proc.terminate()
                out = proc.communicate(timeout=20)[0].decode(errors='replace')
    finally:
        handle.close()
    return count, out


def test_fast_dds_applies_the_profile_to_a_real_node():
    """
    The node announces itself at the initial rate for 3 s: about 30 announcements in 3 s.

    With Fast DDS's defaults only 5 come before the first 3 s pause (6 in the window); a
    profile Fast DDS could not parse would log an XMLPARSER error and fall back to those.
    """
    from artplan_ros.share import share_file

    profile = share_file('config', 'fastdds_discovery.xml')
    count, out = _announcements(profile, window=2.5)
    assert 'node up' in out and 'XMLPARSER' not in out, out
    assert count >= 12, f'{count} announcements in 2.5 s: the profile was not applied\n{out}'
