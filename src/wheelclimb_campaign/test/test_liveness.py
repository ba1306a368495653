"""What tells the campaign the train side is gone, and how soon (issue 21.2, issue 20.4).

Times are the watch's monotonic wall time [s]; the bounds are LivenessSettings' defaults:
heartbeats (sent every 1 s) silent 2 s, the rig's samples (400 Hz) silent 0.75 s within a run,
the first sample due 5 s after StartRun.
"""

from __future__ import annotations

import pytest
from wheelclimb_campaign.liveness import (
    DIAGNOSTICS_STATUS,
    RIG_STATUS,
    GraphView,
    Liveness,
    LivenessSettings,
)

ALL_THERE = GraphView(start_run_served=True, imu_publishers=1, alarm_publishers=1)


def train_side(now_s: float = 0.0) -> Liveness:
    """Both heartbeats heard at ``now_s``, the graph complete, the campaign under way."""
    live = Liveness()
    live.graph(ALL_THERE)
    live.heartbeat(DIAGNOSTICS_STATUS, "no Imu sample for 0.6 s", now_s)
    live.heartbeat(RIG_STATUS, "idle", now_s)
    assert live.missing(now_s, busy_counts=True) is None
    live.arm()
    return live


def test_without_a_rig_the_missing_service_is_named_first() -> None:
    live = Liveness()
    assert live.missing(0.0) == "no /wheelclimb/start_run service (is rig_node running?)"
    live.graph(GraphView(start_run_served=False, imu_publishers=0, alarm_publishers=1))
    live.heartbeat(DIAGNOSTICS_STATUS, "", 0.0)
    assert "start_run" in live.missing(0.1)
    assert live.lost(0.1) is None  # not armed: the start-up wait says what is missing


def test_a_run_needs_both_heartbeats_recent() -> None:
    live = Liveness()
    live.graph(ALL_THERE)
    live.heartbeat(DIAGNOSTICS_STATUS, "", 0.0)
    assert live.missing(0.5) == "no status from rig_node (its /diagnostics)"
    live.heartbeat(RIG_STATUS, "idle", 0.5)
    assert live.missing(2.0) is None
    assert live.missing(2.1).startswith("diagnostics_node silent for 2.10 s")


def test_a_rig_busy_with_another_campaigns_run_holds_the_start() -> None:
    live = train_side()
    live.heartbeat(RIG_STATUS, "running old-01-2mps", 0.5)
    assert live.missing(0.6, busy_counts=True) == "rig_node busy with run 'old-01-2mps'"
    assert live.missing(0.6) is None  # the campaign's own runs: it waits for their results
    live.heartbeat(RIG_STATUS, "idle", 1.0)
    assert live.missing(1.1, busy_counts=True) is None


def test_operator_mode_watches_the_diagnostics_node_only() -> None:
    live = Liveness(rig=False)
    live.heartbeat(DIAGNOSTICS_STATUS, "", 0.0)
    assert live.missing(0.1) is None
    live.arm()
    assert live.lost(2.0) is None
    assert "diagnostics_node silent" in live.lost(2.1)


@pytest.mark.parametrize(
    ("view", "reason"),
    [
        (GraphView(False, 1, 1), "rig_node gone: /wheelclimb/start_run has no server"),
        (GraphView(True, 0, 1), "rig_node gone: /wheelclimb/imu has no publisher"),
        (GraphView(True, 1, 0), "diagnostics_node gone: /wheelclimb/alarm has no publisher"),
    ],
    ids=["service", "imu", "alarm"],
)
def test_a_node_that_left_the_graph_is_lost_at_once_between_runs(view, reason) -> None:
    live = train_side()
    assert live.lost(0.1) is None
    live.graph(view)
    assert live.lost(0.1) == reason


def test_a_silent_heartbeat_is_lost_between_runs_too() -> None:
    live = train_side()
    live.heartbeat(DIAGNOSTICS_STATUS, "", 1.0)
    assert live.lost(2.0) is None
    assert live.lost(2.01).startswith("rig_node silent for 2.01 s")  # the rig's last was at 0


def test_samples_stopping_in_a_run_are_lost_after_the_sample_timeout() -> None:
    live = train_side()
    live.run_started(0.0)
    for t_s in (0.2, 0.2025, 0.205):  # 400 Hz
        live.sample(t_s)
        live.heartbeat(DIAGNOSTICS_STATUS, "", t_s)
        live.heartbeat(RIG_STATUS, "running c-01", t_s)
    assert live.lost(0.955) is None  # a 0.75 s gap: still within the bound
    assert live.lost(0.96).startswith("the rig's samples stopped 0.76 s ago")
    live.run_ended()  # the result came: the silence is the run's end
    assert live.lost(1.3) is None


def test_a_run_whose_first_sample_never_comes_is_lost() -> None:
    live = train_side()
    live.run_started(0.0)
    for t_s in (1.0, 2.0, 3.0, 4.0, 5.0):
        live.heartbeat(DIAGNOSTICS_STATUS, "", t_s)
        live.heartbeat(RIG_STATUS, "running c-01", t_s)
    assert live.lost(5.0) is None
    assert live.lost(5.01) == "no sample from the rig 5.01 s after StartRun"


def test_bounds_must_be_positive() -> None:
    with pytest.raises(ValueError, match="sample_timeout_s"):
        LivenessSettings(sample_timeout_s=0.0)
