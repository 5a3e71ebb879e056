# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The robot's memory: the ART recogniser + the plan library + the knowledge level.

In fleet mode several robots share one Experience, so nothing here depends on
any one robot's state: recall and commit take everything they need as arguments.
"""

from __future__ import annotations

import numpy as np

from .knowledge import KnowledgeLevel
from .ledger import RunLedger
from .plans import ActionPlan, PlanLibrary
from .types import Recognition


def _default_art(**art_params):
    from .art import ShadowedART  # imported lazily: written in parallel (core/art.py)
    return ShadowedART(**art_params)


class Experience:
    """recall(view) -> (Recognition, plan | None); commit(...) -> (stored, k, N)."""

    def __init__(self, art=None, knowledge_reading: str = 'careful', **art_params):
        self.art = art if art is not None else _default_art(**art_params)
        self.library = PlanLibrary()
        self.knowledge = KnowledgeLevel(reading=knowledge_reading)
        self.episodes = 0
        self.ledger = (
            RunLedger()
        )  # served over a network: tickets and committed runs (core/ledger.py)

    @property
    def n_classes(self) -> int:
        return int(self.art.n_classes)

    def initiate(self, views) -> np.ndarray:
        """
        Run the initiation phase (sec. 3.2.2, steps 2-7).

        The initiation phase (sec. 3.2.2, steps 2-7): the network, emptied, is initiated
        with the cluster centres CCS finds among the training structure views; returns
        their indices. The plan library and k are kept (they hold no classes yet).
        """
        return self.art.initiate(np.asarray(views, dtype=np.uint8))

    def recall(
        self, view: np.ndarray, learn: bool = True
    ) -> tuple[Recognition, ActionPlan | None]:
        """Classify the structure view (working mode learns) and return its class's plan."""
        x = np.asarray(view, dtype=np.uint8)
        rec = self.art.learn(x) if learn else self.art.classify(x)
        plan = self.library.get(rec.class_id) if rec.class_id >= 0 else None
        return rec, plan

    def commit(self, class_id: int, plan: ActionPlan | None, path_length: int,
               reached_goal: bool, plan_failed: bool = False) -> tuple[bool, float, int]:
        """
        Keep `plan` for the class if it is better or the stored plan failed.

        Keep `plan` if better than the stored one, or in its place when the stored plan
        failed on this episode (its negative reward); record the path for k (eqs. 15-16).
        """
        self.episodes += 1
        stored = False
        if reached_goal and class_id >= 0:
            stored = self.library.offer(class_id, plan, replace_stored=plan_failed)
            self.knowledge.record(class_id, path_length)
        return stored, self.knowledge_level(), self.n_classes

    def knowledge_level(self) -> float:
        return self.knowledge.value(self.n_classes)

    def to_state(self) -> dict:
        """Plain dict of JSON-able values and numpy arrays (no pickle)."""
        state = {'format': 1, 'episodes': self.episodes, 'art': self.art.to_state(),
                 'plans': self.library.to_state(), 'knowledge': self.knowledge.to_state()}
        if (
            self.ledger.runs
        ):  # only a served experience has runs: the in-process one stays as it was
            state['runs'] = self.ledger.to_state()
        return state

    @classmethod
    def from_state(cls, state: dict, art_cls=None) -> 'Experience':
        if art_cls is None:
            from .art import ShadowedART as art_cls
        exp = cls(art=art_cls.from_state(state['art']))
        exp.library = PlanLibrary.from_state(state.get('plans', {}))
        exp.knowledge = KnowledgeLevel.from_state(state.get('knowledge', {}))
        exp.episodes = int(state.get('episodes', 0))
        exp.ledger = RunLedger.from_state(state.get('runs', {}))
        return exp
