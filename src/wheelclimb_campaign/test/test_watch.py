"""The live fail-safe watch: what stops a campaign during a run, and when (issue 13)."""

from __future__ import annotations

import pytest
from wheelclimb_campaign.liveness import Liveness
from wheelclimb_campaign.rules import DERAILING, FAIL_SAFE
from wheelclimb_campaign.watch import (
    CRITERIA_STATUS,
    DIAGNOSTICS_STATUS,
    ERROR,
    OK,
    STALE,
    WARN,
    LiveWatch,
    WatchSettings,
)
from wheelclimb_diag.peak_counter import AlarmState as S


def running(now_s: float = 0.0) -> LiveWatch:
    """A run under way in operator mode (no rig: only the diagnostics node is watched)."""
    watch = LiveWatch(liveness=Liveness(rig=False))
    watch.status(DIAGNOSTICS_STATUS, STALE, "no Imu sample for 0.6 s", now_s)  # between runs
    watch.liveness.arm()
    assert watch.start_run(now_s) is None
    return watch


def test_no_run_starts_without_a_status_from_the_diagnostics_node() -> None:
    decision = LiveWatch(liveness=Liveness(rig=False)).start_run(10.0)
    assert decision.kind == FAIL_SAFE and "no status from diagnostics_node" in decision.reason
    assert "cannot be seen" in decision.reason


def test_an_error_anywhere_stops_at_once_and_forbids_the_next_run() -> None:
    watch = running()
    assert watch.status(CRITERIA_STATUS, WARN, "gap of 0.5 s", 0.1) is None
    decision = watch.status(CRITERIA_STATUS, ERROR, "non-finite sample", 0.2)
    assert decision.kind == FAIL_SAFE and "ERROR" in decision.reason
    assert watch.trigger_s == 0.2
    watch.run_ended()
    assert watch.start_run(0.3) is decision


def test_climbing_stops_at_once() -> None:
    watch = running()
    watch.alarm(S.NORMAL, 0.1)
    assert watch.alarm(S.CLIMBING, 0.2).kind == DERAILING


def test_stale_before_the_run_is_live_is_the_silence_before_its_first_sample() -> None:
    watch = running()
    assert watch.alarm(S.STALE, 0.1) is None  # warm-up, or the rig still simulating
    assert watch.status(DIAGNOSTICS_STATUS, STALE, "no Imu", 0.5) is None
    assert watch.check(5.0) is not None  # but the heartbeat is due: 2 s (liveness)


def test_stale_after_live_stops_unless_the_result_follows_within_the_grace() -> None:
    watch = running()
    watch.status(DIAGNOSTICS_STATUS, OK, "", 0.5)
    watch.alarm(S.NORMAL, 0.5)
    watch.alarm(S.STALE, 1.0)
    assert watch.check(1.4) is None  # within end_grace_s = 0.5 s
    decision = watch.check(1.6)
    assert decision.kind == FAIL_SAFE and "STALE" in decision.reason
    assert watch.trigger_s == 1.0  # the STALE's arrival: the stop comes 0.6 s after it

    normal_end = running()
    normal_end.alarm(S.NORMAL, 0.5)
    normal_end.alarm(S.STALE, 1.0)
    normal_end.run_ended()  # the rig's result came: the silence is the run's end
    normal_end.status(DIAGNOSTICS_STATUS, STALE, "no Imu sample", 2.9)  # its heartbeat goes on
    assert normal_end.check(3.0) is None


def test_a_silent_diagnostics_node_stops_the_run() -> None:
    watch = running(now_s=0.0)
    watch.status(DIAGNOSTICS_STATUS, OK, "", 1.0)
    assert watch.check(2.9) is None
    decision = watch.check(3.1)
    assert decision.kind == FAIL_SAFE and "silent" in decision.reason


def test_the_grace_must_leave_the_one_second_stop() -> None:
    with pytest.raises(ValueError, match="end_grace_s"):
        WatchSettings(end_grace_s=1.0)
