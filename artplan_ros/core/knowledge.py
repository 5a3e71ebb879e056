# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The robot's knowledge level k, eqs. 15-16 (paper, sec. 4.1)."""

from __future__ import annotations

from dataclasses import dataclass, field

READINGS = ('careful', 'printed')


@dataclass
class KnowledgeLevel:
    """
    k = sum_i k_i over the N output neurons (eq. 15).

    careful (default): k_i = mean path length of class i / path length of its latest
    sample, so k_i ~ 1 for a stable class and k ~ N; it jumps when classes appear.
    printed: k_i = latest / mean, the overline labels as printed (eq. 16).
    Only episodes that reached the goal are solutions and count.
    """

    reading: str = 'careful'
    lengths: dict[int, list[int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.reading not in READINGS:
            raise ValueError(f'reading must be one of {READINGS}')

    def record(self, class_id: int, path_length: int) -> None:
        if class_id >= 0 and path_length > 0:
            self.lengths.setdefault(int(class_id), []).append(int(path_length))

    def class_level(self, class_id: int) -> float:
        """k_i, eq. 16."""
        d = self.lengths.get(int(class_id))
        if not d:
            return 0.0
        mean, latest = sum(d) / len(d), d[-1]
        return mean / latest if self.reading == 'careful' else latest / mean

    def value(self, n_classes: int | None = None) -> float:
        """k, eq. 15 (classes without a solved episode contribute 0)."""
        ids = self.lengths if n_classes is None else [i for i in self.lengths if i < n_classes]
        return float(sum(self.class_level(i) for i in ids))

    def to_state(self) -> dict:
        return {'reading': self.reading,
                'lengths': {str(k): list(v) for k, v in sorted(self.lengths.items())}}

    @classmethod
    def from_state(cls, state: dict) -> 'KnowledgeLevel':
        return cls(
            reading=state.get('reading', 'careful'),
            lengths={int(k): [int(x) for x in v] for k, v in state.get('lengths', {}).items()},
        )
