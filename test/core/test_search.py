# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Each branch of the searching strategy (steps 0-3) driven by a constructed situation."""

from artplan_ros.core.search import SearchStrategy, Situation
from artplan_ros.core.types import Direction, Move, MoveOutcome

F, B, L, R = Direction.FORWARD, Direction.BACKWARD, Direction.LEFT, Direction.RIGHT


class Draws:
    """A generator stub: randint returns the scripted values and records the calls."""

    def __init__(self, *values):
        self.values = list(values)
        self.calls = []

    def randint(self, a, b):
        self.calls.append((a, b))
        return self.values.pop(0)


def sit(front=False, left=False, right=False, back=False, path_move=Move(F, 3),
        path_blocked=None, at_goal=False, free=4):
    if path_blocked is None:
        path_blocked = front
    return Situation(at_goal=at_goal, path_move=path_move, path_blocked=path_blocked,
                     front=front, left=left, right=right, back=back,
                     free_front=0 if front else free, free_left=0 if left else free,
                     free_right=0 if right else free, free_back=0 if back else free)


def moved(move, n=None):
    n = move.distance if n is None else n
    return MoveOutcome(move, n, n < move.distance, (0, 0), False)


def run(strategy, s, rng, n=1):
    out = []
    for _ in range(n):
        d = strategy.step(s, rng)
        out.append(d)
        if d.move is not None:
            strategy.observe(moved(d.move))
    return out


def test_step0_goal_reached():
    d = SearchStrategy().step(sit(at_goal=True, front=True), Draws())
    assert d.move is None and d.branch == 'goal'


def test_step1_follow_path_when_no_obstacle_on_it():
    d = SearchStrategy().step(sit(path_move=Move(L, 2)), Draws())
    assert d.branch == 'follow_P' and d.move == Move(L, 2)


def test_step2_forward_when_obstacle_only_at_side():
    s = sit(left=True, path_blocked=True, path_move=Move(L, 1))
    d = SearchStrategy(small_step=1, large_step=3).step(s, Draws())
    assert d.branch == 'forward' and d.move == Move(F, 3)


def test_step3_random_direction_r_above_49_is_right():
    rng = Draws(50)
    d = SearchStrategy(small_step=2).step(sit(front=True), rng)
    assert rng.calls == [(0, 99)]
    assert d.branch == 'avoid' and d.move == Move(R, 2)
    rng = Draws(49)
    d = SearchStrategy(small_step=2).step(sit(front=True), rng)
    assert d.move == Move(L, 2)


def test_step3_four_small_steps_then_reversal_then_other_side():
    st = SearchStrategy(small_step=1, large_step=3)
    rng = Draws(80)
    ds = run(st, sit(front=True), rng, n=10)
    moves = [d.move for d in ds]
    assert moves[:4] == [Move(R, 1)] * 4 and st.right_cycle == 5
    assert ds[4].branch == 'reverse' and moves[4] == Move(L, 4)       # moveLeft(4 steps)
    assert moves[5:9] == [Move(L, 1)] * 4
    assert ds[9].branch == 'reverse' and moves[9] == Move(R, 4)
    assert len(rng.calls) == 1          # careful reading: R drawn once per round


def test_step3_both_cycles_spent_larger_steps_then_backward():
    st = SearchStrategy(small_step=1, large_step=3)
    rng = Draws(80, 10, 90)
    ds = run(st, sit(front=True), rng, n=21)
    assert ds[10].branch == 'larger' and ds[10].move == Move(L, 3)   # new round, R=10: left
    assert all(d.move.distance == 3 for d in ds[10:14])
    assert ds[20].branch == 'backward' and ds[20].move.direction == B


def test_step3_blocked_side_reverses_at_once():
    st = SearchStrategy(small_step=2)
    d = st.step(sit(front=True, right=True), Draws(99))
    assert d.move == Move(L, 2)          # right spent at once, nothing to come back from
    assert st.right_cycle == 5


def test_cul_de_sac_goes_backward():
    st = SearchStrategy(small_step=1, large_step=2)
    d = run(st, sit(front=True, left=True, right=True), Draws(10, 60, 30), n=1)[0]
    assert d.branch == 'backward' and d.move == Move(B, 2)


def test_forward_pass_resets_the_avoidance():
    st = SearchStrategy()
    run(st, sit(front=True), Draws(70), n=2)
    assert st.active and st.right_cycle == 2
    st.step(sit(right=True, path_blocked=True), Draws())
    assert not st.active and st.right_cycle == 0


def test_literal_reading_redraws_r_every_time():
    st = SearchStrategy(small_step=1, redraw_each_step=True)
    rng = Draws(80, 10, 80)
    ds = run(st, sit(front=True), rng, n=3)
    assert [d.move.direction for d in ds] == [R, L, R]
    assert len(rng.calls) == 3


def test_literal_reversal_is_four_steps_even_after_a_short_side():
    st = SearchStrategy(small_step=2, literal_reversal=True)
    d1 = st.step(sit(front=True), Draws(70))
    st.observe(moved(d1.move, 1))     # the side was shorter than asked
    s2 = sit(front=True, right=True)
    d2 = st.step(s2, Draws())
    assert d2.branch == 'reverse' and d2.move == Move(L, 8)
    st2 = SearchStrategy(small_step=2)
    st2.observe(moved(st2.step(sit(front=True), Draws(70)).move, 1))
    assert st2.step(s2, Draws()).move == Move(L, 1)   # careful: back by what was travelled
