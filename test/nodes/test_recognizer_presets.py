# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The registered recognizer preset (config/recognizer-registered.yaml) on a real recognizer node.

Two recognizers run side by side over Fast DDS on the test's own domain, one
with the paper's defaults (config/artplan.yaml) and one with the preset file
passed after it, each in its own namespace. Both learn the same structure view
through the `classify` service; only the registered one recognises the same
structure moved by 2 cells.
"""

from __future__ import annotations

import numpy as np
import pytest
from ros_helpers import PARAMS_FILE, REPO

pytestmark = [pytest.mark.ros, pytest.mark.slow]

PRESET_FILE = REPO / 'config' / 'recognizer-registered.yaml'
PAPER_FILE = REPO / 'config' / 'recognizer-paper.yaml'


def _view():
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VisionSensor
    sc = load_scenarios(REPO / 'config' / 'scenarios' / 'training.yaml')[0]
    x = VisionSensor().structure_view(sc.grid, sc.start)
    assert x.any() and not (x[-2:].any() or x[:, -2:].any())   # a 2-cell move clips nothing
    return x


def test_registered_recognizer_node_recognises_a_shifted_structure(procs, ros):
    from artplan_msgs.srv import Classify
    from artplan_ros.convert import grid_to_occupancy
    from rcl_interfaces.srv import GetParameters

    base = ('--params-file', str(PARAMS_FILE))
    nodes = {'paper': procs.node('recognizer', *base, '--params-file', str(PAPER_FILE),
                                 '-r', '__ns:=/paper'),
             'registered': procs.node('recognizer', *base, '--params-file', str(PRESET_FILE),
                                      '-r', '__ns:=/registered')}
    x = _view()
    moved = np.roll(x, (2, 2), axis=(0, 1))
    got = {}
    for ns, node in nodes.items():
        cli = ros.node.create_client(Classify, f'/{ns}/classify')
        first = ros.call(cli, Classify.Request(episode=1, robot='t',
                         view=grid_to_occupancy(x), learn=True), 90)
        assert first.ok and first.recognition.new_class, (first.error, node.output()[-2000:])
        again = ros.call(cli, Classify.Request(episode=2, robot='t',
                         view=grid_to_occupancy(moved), learn=False))
        assert again.ok, again.error
        got[ns] = (first.recognition.class_id,
                   again.recognition.class_id, again.recognition.choice)
        pcli = ros.node.create_client(GetParameters, f'/{ns}/recognizer/get_parameters')
        value = ros.call(pcli, GetParameters.Request(
            names=['registration'])).values[0].string_value
        assert value == ('centroid' if ns == 'registered' else 'none'), node.output()[-2000:]
    cls, moved_cls, choice = got['registered']
    assert moved_cls == cls and choice == pytest.approx(1.0), got
    assert got['paper'][1] == - \
        1, f"the paper's reading recognises the shift too: the test shows nothing ({got})"


def _wait_output(proc, needle: str, timeout: float) -> bool:
    import time
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if needle in proc.output():
            return True
        if proc.popen.poll() is not None:
            break
        time.sleep(0.1)
    return needle in proc.output()


def test_a_loaded_network_keeps_its_values_and_the_node_says_so(procs, tmp_path):
    """
    Check that a loaded network keeps its values and the node says so.

    The preset given with a knowledge file made by the paper's reading: the file's network
    is used (nothing learned is reinterpreted) and the log names every value that differs.
    """
    from artplan_ros.core.persistence import save_knowledge
    from knowledge_helpers import trained_experience

    know = tmp_path / 'paper.knowledge.json'
    save_knowledge(know, trained_experience(episodes=4))
    before = know.read_bytes()
    node = procs.node(
        'recognizer',
        '--params-file',
        str(PARAMS_FILE),
        '--params-file',
        str(PRESET_FILE),
        '-p',
        f'knowledge_file:={know}',
    )
    assert _wait_output(node, 'keeps the values it learned with', 120), node.output()[-2000:]
    line = next(t for t in node.output().splitlines() if 'keeps the values' in t)
    assert (
        "registration 'none' (parameter: 'centroid')" in line
        and 'rho 0.5 (parameter: 0.65)' in line
    ), line
    assert node.popen.poll() is None and know.read_bytes() == before


def test_an_unknown_registration_stops_the_node_with_the_reason(procs):
    node = procs.node('recognizer', '--params-file', str(PARAMS_FILE), '-p', 'registration:=pca')
    assert node.wait(120) == 2, node.output()[-2000:]
    assert 'registration must be one of' in node.output() and 'Traceback' not in node.output()
