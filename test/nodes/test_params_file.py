# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""config/artplan.yaml equals what the nodes declare, so the file cannot drift from the code."""

from __future__ import annotations

from artplan_ros.nodes import params_file
from conftest import REPO
import yaml

PARAMS_FILE = REPO / 'config' / 'artplan.yaml'


def test_committed_file_is_the_generated_one():
    assert PARAMS_FILE.read_text() == params_file.render(), (
        'config/artplan.yaml has drifted from the declared parameters: regenerate it with '
        '`python -m artplan_ros.nodes.params_file > config/artplan.yaml`')


def test_every_declared_parameter_is_in_the_file_with_its_default():
    values = yaml.safe_load(PARAMS_FILE.read_text())['/**']['ros__parameters']
    for node, params in params_file.node_params():
        for p in params:
            assert p.name in values, f'{node}.{p.name} missing from the file'
            assert values[p.name] == p.default and type(values[p.name]) is type(p.default), \
                f'{node}.{p.name}: file has {values[p.name]!r}, node declares {p.default!r}'


def test_a_changed_default_changes_the_file(monkeypatch):
    from artplan_ros.nodes.world import WorldNode

    changed = [
        p if p.name != 'max_move_distance' else type(p)(p.name, 7, p.description, p.lo, p.hi)
        for p in WorldNode.PARAMS
    ]
    monkeypatch.setattr(WorldNode, 'PARAMS', changed)
    assert 'max_move_distance: 7' in params_file.render()
    assert params_file.render() != PARAMS_FILE.read_text()


def test_paper_recognizer_file_is_the_constructor_defaults():
    """
    Check that the paper's recognizer file holds the constructor defaults.

    config/recognizer-paper.yaml = core.art.PAPER_PARAMS (ShadowedART's own defaults) + the
    full view; the graph's defaults are RECOGNIZER_DEFAULTS and VIEW_DEFAULTS.
    """
    import inspect

    from artplan_ros.core.art import PAPER_PARAMS, RECOGNIZER_DEFAULTS, ShadowedART
    from artplan_ros.core.vision import VIEW_DEFAULTS, VisionSensor

    values = yaml.safe_load(
        (REPO / 'config' / 'recognizer-paper.yaml').read_text())['/**']['ros__parameters']
    assert values == {**PAPER_PARAMS, 'view_cols': 20}
    sig = inspect.signature(ShadowedART.__init__).parameters
    assert {k: sig[k].default for k in PAPER_PARAMS} == PAPER_PARAMS
    assert inspect.signature(VisionSensor.__init__).parameters['view_cols'].default == 20
    graph = yaml.safe_load(PARAMS_FILE.read_text())['/**']['ros__parameters']
    assert {k: graph[k] for k in RECOGNIZER_DEFAULTS} == RECOGNIZER_DEFAULTS
    assert {k: graph[k] for k in VIEW_DEFAULTS} == VIEW_DEFAULTS


def test_registered_recognizer_file_is_the_preset_and_only_declared_names():
    """Check config/recognizer-registered.yaml against core.art.REGISTERED_PARAMS."""
    from artplan_ros.core.art import REGISTERED_PARAMS
    from artplan_ros.nodes.recognizer import experience_params

    values = yaml.safe_load(
        (REPO / 'config' / 'recognizer-registered.yaml').read_text())['/**']['ros__parameters']
    assert values == REGISTERED_PARAMS
    declared = {p.name: p for p in experience_params()}
    for name, value in values.items():
        assert name in declared, f'{name} is not a recognizer parameter'
        assert type(value) is type(declared[name].default), name
