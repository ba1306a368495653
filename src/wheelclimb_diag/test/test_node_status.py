"""What the nodes report on /diagnostics: silence, and levels and counts across scorers."""

from __future__ import annotations

import math

from wheelclimb_diag.node_status import (
    STALE_AFTER_NS,
    ScoringSummary,
    StreamWatch,
    silence,
    stale_stamp_ns,
    worse,
)
from wheelclimb_diag.scoring import ForceSample, PulseScorer, ScoringConfig


def test_silence_is_nothing_received_for_the_timeout() -> None:
    assert silence(None, 5.0, 1.0, "Imu") == "no Imu sample yet"
    assert silence(4.5, 5.0, 1.0, "Imu") is None
    assert silence(3.0, 5.0, 1.0, "Imu") == "no Imu sample for 2 s"


def test_worse_ranks_stale_above_error() -> None:
    assert worse("OK", "WARN") == worse("WARN", "OK") == "WARN"
    assert worse("ERROR", "STALE") == "STALE"


def sample(t_s: float, lv: float) -> ForceSample:
    return ForceSample(t_s=t_s, lv=lv, lateral_n=22.0 * lv, vertical_n=22.0, speed_mps=5.0)


def test_a_retired_scorers_level_and_counts_reach_the_next_report() -> None:
    summary = ScoringSummary()
    scorer = PulseScorer(ScoringConfig())
    summary.received(0.0)
    for k in range(10):
        scorer.push(sample(1.0 + k / 400, 1.2 if 3 <= k < 8 else 0.0))
    scorer.push(sample(1.0 + 9 / 400, math.nan))  # the run ends on a NaN: ERROR
    summary.retire(scorer)  # new parameters: the node drops this scorer
    scorer = PulseScorer(ScoringConfig())
    scorer.push(sample(3.0, 0.0))
    level, message, values = summary.report(scorer, now_s=0.5, timeout_s=1.0)
    assert level == "ERROR" and "non-finite" in message
    assert values["samples_accepted"] == 10 + 1
    assert values["samples_non_finite"] == 1
    assert values["pulses"] == 1
    level, _, values = summary.report(scorer, now_s=0.6, timeout_s=1.0)
    assert level == "OK" and values["samples_accepted"] == 11  # a new window, same totals


def test_rejected_samples_are_no_silence() -> None:
    summary = ScoringSummary()
    scorer = PulseScorer(ScoringConfig())
    assert summary.report(scorer, now_s=0.0, timeout_s=1.0)[:2] == (
        "STALE",
        "no WheelRailForces sample yet",
    )
    for k in range(300):  # 3 s of NaN at 100 Hz, reported every second
        summary.received(k / 100)
        scorer.push(sample(1.0 + k / 100, math.nan))
        if k % 100 == 99:
            level, message, _ = summary.report(scorer, now_s=k / 100 + 0.01, timeout_s=1.0)
            assert level == "ERROR" and "non-finite" in message
    assert summary.report(scorer, now_s=4.5, timeout_s=1.0)[0] == "STALE"


def test_the_report_names_the_worst_issue_not_the_last() -> None:
    # A NaN (ERROR) then a bridged interval (WARN) in one window: the message is the NaN's.
    summary = ScoringSummary()
    scorer = PulseScorer(ScoringConfig())
    summary.received(0.0)
    for k in range(10):
        scorer.push(sample(1.0 + k / 400, 0.0))
    scorer.push(sample(1.0 + 10 / 400, math.nan))
    scorer.push(sample(1.0 + 11 / 400, 0.0))
    assert "bridged" in scorer.last_issue
    level, message, _ = summary.report(scorer, now_s=0.5, timeout_s=1.0)
    assert level == "ERROR" and "non-finite" in message


def test_stale_is_stamped_just_after_the_last_sample_in_its_time_base():
    last_ns = 2_500_000_000  # the rig's run ending at 2.5 s of its own clock
    stamp = stale_stamp_ns(last_ns)
    assert last_ns < stamp < last_ns + 2_500_000  # before the next 400 Hz sample could come
    assert stamp - last_ns == STALE_AFTER_NS
    # At epoch stamps (a logger's bag), the offset survives float seconds.
    epoch_ns = 1_798_000_000_123_456_789
    assert stale_stamp_ns(epoch_ns) / 1e9 > epoch_ns / 1e9
    assert stale_stamp_ns(None) == 0  # before any sample: no time, not the wall clock


def test_a_watched_stream_is_logged_when_it_starts_stops_and_resumes_each_once():
    watch = StreamWatch("WheelRailForces", "/wheelclimb/wheel_forces", timeout_s=0.5)
    assert watch.check(10.0) is None  # nothing yet: the start-up line says what it waits for
    assert watch.received(1.0) == "WheelRailForces samples on /wheelclimb/wheel_forces"
    assert watch.received(1.1) is None
    assert watch.check(1.5) is None  # 0.4 s: not silent yet
    stopped = watch.check(1.7)
    assert (
        stopped == "no WheelRailForces sample on /wheelclimb/wheel_forces for 0.5 s: "
        "waiting for the next"
    )
    assert watch.check(5.0) is None  # said once per silence
    resumed = watch.received(6.1)
    assert resumed == "WheelRailForces samples on /wheelclimb/wheel_forces again after 5 s"
    assert watch.received(6.2) is None
