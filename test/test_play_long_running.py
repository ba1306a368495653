"""Bags played one after another into ONE long-running diagnostics_node (issue 20): every play,
at rates 1 and 4, gives the alarm transitions of ``wheelclimb-diag detect --bag``, no sample
lost and no state carried from the bag before; on one host and across two network namespaces.

What a play must give: test/long_running.py (:func:`long_running.judge`). One try of each bag at
each rate per setting, each bag following another one (the 20-try figures:
src/wheelclimb_bag/benchmarks/play_repeat.py, docs in src/wheelclimb_bag/docs/bag.md).
"""

from __future__ import annotations

import dataclasses

import pytest

pytest.importorskip("rclpy", reason="system tests need the built workspace (make test)")

import two_hosts
from long_running import BAGS, NO_SAMPLE_ISSUES, STALE_AFTER_NS, Expected, LongRunning, judge

RATES = (1.0, 4.0)
#: A made-up bag: samples 0..1 s, NORMAL at 40 ms, flange contact at 180 ms, one peak.
EXPECTED = Expected([(0.04, 0), (0.18, 1)], [-0.05], 0, 10**9, 401)
BEFORE = dict.fromkeys(("accepted", "backwards", *NO_SAMPLE_ISSUES), "0")


def segment(peaks=(-0.05,), closing_ns=10**9 + STALE_AFTER_NS, first_peaks=()) -> list[dict]:
    """A play's alarms as the listener prints them."""
    return [
        {"state": 0, "stamp_ns": 40_000_000, "peaks": list(first_peaks)},
        {"state": 1, "stamp_ns": 180_000_000, "peaks": list(peaks)},
        {"state": 6, "stamp_ns": closing_ns, "peaks": list(peaks)},
    ]


def after(**grown: int) -> dict:
    """/diagnostics values after a play of EXPECTED's 401 samples, or as ``grown``."""
    return dict(BEFORE, **{key: str(value) for key, value in {"accepted": 401, **grown}.items()})


def test_judge_takes_a_play_that_gave_detects_answer():
    assert judge(segment(), BEFORE, after(backwards=1), EXPECTED) is None


@pytest.mark.parametrize(
    ("alarms", "grown", "fault"),
    [
        (segment(closing_ns=10**9 - 2_500_000 + STALE_AFTER_NS), {}, "closing STALE"),
        (segment(peaks=(-0.02, -0.05)), {}, "peaks"),
        (segment(first_peaks=(-0.02,)), {}, "peaks"),  # wrong only in the NORMAL alarm: kept
        (segment()[1:], {}, "transitions"),
        (segment(), {"accepted": 400}, "diagnostics counts"),
        (segment(), {"bridged": 1}, "diagnostics counts"),
        (segment(), {"backwards": 2}, "diagnostics counts"),
    ],
    ids=[
        "last sample lost",
        "a peak carried over",
        "first alarm",
        "a transition lost",
        "a sample lost",
        "a sample bridged",
        "a second restart",
    ],
)
def test_judge_refuses_a_play_that_lost_samples_or_kept_state(alarms, grown, fault):
    assert fault in (judge(alarms, BEFORE, after(**grown), EXPECTED) or "")


def test_an_alarm_outside_the_bag_or_a_stale_inside_is_refused():
    late = dataclasses.replace(EXPECTED, last_ns=150_000_000)
    assert "outside" in judge(segment(), BEFORE, after(), late)
    stalled = segment()
    stalled.insert(1, {"state": 6, "stamp_ns": 100_000_000, "peaks": []})
    assert "STALE inside" in judge(stalled, BEFORE, after(), EXPECTED)


def play_all(setup: LongRunning) -> dict[str, str | None]:
    """Each bag at each rate, one after another: {case: why it failed, or None}."""
    return {f"{bag.name} rate {rate:g}": setup.play(bag, rate) for bag in BAGS for rate in RATES}


@pytest.mark.ros
@pytest.mark.slow
def test_every_bag_played_into_one_long_running_node_gives_detects_transitions(ros_env):
    setup = LongRunning(ros_env)
    try:
        results = play_all(setup)
    finally:
        setup.close()
    assert not {case: why for case, why in results.items() if why}, setup.output()[-2000:]


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.skipif(two_hosts.unavailable() is not None, reason=str(two_hosts.unavailable()))
def test_across_two_namespaces_every_bag_gives_detects_transitions(ros_env):
    hosts = two_hosts.HostPair(ros_env)
    try:
        setup = LongRunning(ros_env, hosts)
        results = play_all(setup)
    finally:
        hosts.remove()
    assert not {case: why for case, why in results.items() if why}, setup.output()[-2000:]
