"""The "matched and held" wait shared by the bag player and rig_node, on a fake clock."""

from __future__ import annotations

from wheelclimb_sim.matching import matched_counts, wait_matched_and_held


def test_counts_only_when_each_topic_has_its_minimum_all_matched():
    assert matched_counts([(1, 1, 1), (2, 2, 1)]) == (1, 2)
    assert matched_counts([(1, 1, 1), (0, 0, 1)]) is None  # no subscriber known yet
    assert matched_counts([(2, 1, 1)]) is None  # one known, not matched yet
    assert matched_counts([(0, 0, 0)]) == (0,)  # a topic that expects none
    assert matched_counts([]) == ()


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t

    def step(self) -> bool:
        self.t += 0.25
        return True


def test_the_wait_ends_when_the_counts_held_for_the_hold_time():
    clock = FakeClock()
    # unmatched until 0.5 s, then one subscriber, a second one at 1.0 s, then still
    polls = iter([None, None, (1,), (1,), (2,)] + [(2,)] * 20)
    assert wait_matched_and_held(lambda: next(polls), clock.step, 10.0, hold_s=1.0, now=clock)
    assert clock.t == 2.0  # (2,) first seen at 1.0 s, held 1.0 s


def test_counts_that_keep_changing_or_never_match_time_out():
    clock = FakeClock()
    changing = iter(range(100))
    assert not wait_matched_and_held(lambda: (next(changing),), clock.step, 3.0, now=clock)
    assert clock.t == 3.0
    clock = FakeClock()
    assert not wait_matched_and_held(lambda: None, clock.step, 3.0, now=clock)


def test_a_step_that_gives_up_ends_the_wait_unmatched():
    clock = FakeClock()
    assert not wait_matched_and_held(lambda: (1,), lambda: False, 10.0, now=clock)
