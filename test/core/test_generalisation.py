# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Issue 13: the section-4 protocol's claims on the robot's default recognizer and view.

The recognizer and view are the graph's defaults (config/artplan.yaml through
experiment.core_params), the ones `artplan experiment` uses. Each claim is shown
beside the control that makes it fail: no initiation phase, no length learning.
"""

from __future__ import annotations

import random

from artplan_ros.core.engine import run_scenarios
from artplan_ros.core.experience import Experience
from artplan_ros.core.generator import generate_random_set
from artplan_ros.core.planner import Planner
from artplan_ros.core.scenarios import load_scenarios
from artplan_ros.core.vision import shift_views, VisionSensor
from artplan_ros.experiment import core_params
from conftest import REPO
import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score

TRAINING = load_scenarios(REPO / 'config' / 'scenarios' / 'training.yaml')
PARAMS = core_params()


def _robot(initiation: bool) -> tuple[Experience, VisionSensor]:
    vision = VisionSensor(**PARAMS.get('vision', {}))
    experience = Experience(**PARAMS.get('recognizer', {}))
    if initiation:
        experience.initiate(vision.structure_views(TRAINING))
    return experience, vision


def _train(order_seed: int | None, initiation: bool, seed: int = 0, **planner):
    """One training run (organised order if order_seed is None); (experience, {name: class})."""
    experience, vision = _robot(initiation)
    order = list(range(len(TRAINING)))
    if order_seed is not None:
        random.Random(order_seed).shuffle(order)
    scenarios = [TRAINING[i] for i in order]
    res = run_scenarios(scenarios, Planner(seed=seed, **{**PARAMS.get('planner', {}), **planner}),
                        experience, vision)
    return experience, {r.scenario: r.class_id for r in res}


def _ari(a: dict, b: dict) -> float:
    names = sorted(a)
    return float(adjusted_rand_score([a[n] for n in names], [b[n] for n in names]))


def test_order_invariance_needs_the_initiation_phase():
    """
    Check that order invariance needs the initiation phase.

    The organised and random-order partitions agree (ARI >= 0.9) with CCS initiation,
    and do not without it (seeds 0, 2, 4 of the random order).
    """
    with_init, without = [], []
    for seed in (0, 2, 4):
        for init, out in ((True, with_init), (False, without)):
            _, organised = _train(None, init, seed)
            _, shuffled = _train(seed, init, seed)
            out.append(_ari(organised, shuffled))
    print(f'ARI with initiation {with_init}, without {without}')
    assert min(with_init) >= 0.9
    assert min(without) < 0.9


def test_initiation_uses_at_most_a_quarter_of_the_samples_as_centres():
    experience, vision = _robot(False)
    centres = experience.initiate(vision.structure_views(TRAINING))
    assert 1 <= len(centres) <= len(TRAINING) // 4
    assert len(set(centres.tolist())) == len(centres)
    assert experience.n_classes <= len(centres)       # similar centres may share a neuron


def _solved_from_experience(length_learning: bool) -> int:
    experience, _ = _train(0, True, 0, length_learning=length_learning)
    vision = VisionSensor(**PARAMS.get('vision', {}))
    test_set = generate_random_set(seed=77)           # a fixed generated set, not a test set
    planner = Planner(seed=0, **{**PARAMS.get('planner', {}), 'length_learning': length_learning})
    res = run_scenarios(test_set, planner, experience, vision, phase='test')
    assert all(r.reached_goal for r in res)
    for r in res:  # a fallback says where in the plan and why; a search without a plan says why
        failed_at, reason = r.extra['plan_failed_at'], r.extra['fallback_reason']
        if failed_at is not None:
            assert r.used_plan and isinstance(reason, str) and reason
        elif r.searched:
            assert isinstance(reason, str) and reason, r.scenario
        else:
            assert reason is None, r.scenario
    return sum(r.used_plan and not r.searched and r.reached_goal for r in res)


def test_length_learning_solves_more_from_experience():
    on, off = _solved_from_experience(True), _solved_from_experience(False)
    print(f'solved from experience: length learning on {on}, off {off} (of 20)')
    assert on > off


@pytest.mark.parametrize('recognizer', ['default', 'paper'])
def test_one_cell_shifts_keep_their_class(recognizer):
    """
    Check that one-cell shifts keep their class.

    Training structures moved one cell in each of the 8 directions trigger their own class
    in >= 90 % of cases with the robot's recognizer; the paper's reading is the control.
    """
    from artplan_ros.core.art import PAPER_PARAMS, ShadowedART

    vision = VisionSensor(**PARAMS.get('vision', {}))
    art_params = PARAMS.get('recognizer', {}) if recognizer == 'default' else PAPER_PARAMS
    art_params = {k: v for k, v in art_params.items() if k != 'knowledge_reading'}
    views = vision.structure_views(TRAINING)
    net = ShadowedART(**art_params)
    labels = net.fit(views)
    hits = [np.mean(net.classify_many(shift_views(views, dr, dc)) == labels)
            for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
    rate = float(np.mean(hits))
    print(f'{recognizer}: 1-cell shifts keep their class in {rate:.3f}')
    if recognizer == 'default':
        assert rate >= 0.9
    else:
        assert rate < 0.9
