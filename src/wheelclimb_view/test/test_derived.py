"""The live view's derived channels: peak markers, rest band, climbing L/V, campaign course."""

from __future__ import annotations

import json

import pytest
from wheelclimb_diag.peak_counter import PeakCounterSettings
from wheelclimb_view.derived import (
    SCHEMAS,
    CampaignTrack,
    PeakMarkers,
    climbing_lv,
    encode,
    guarded,
    rest_band,
)


def strict_json(data: bytes) -> dict:
    """Parsed as a strict JSON parser (a Foxglove client's) does: NaN and Infinity refused."""

    def refuse(constant: str):
        raise ValueError(f"{constant} is not JSON")

    return json.loads(data, parse_constant=refuse)


def test_each_peak_is_marked_once_at_its_own_stamp():
    markers = PeakMarkers()
    first = markers.update([1.25], [0.061])
    assert first == [(1_250_000_000, {"lateral_velocity_mps": 0.061, "peak": 1})]
    assert markers.update([1.25], [0.061]) == []  # the same alarm's peaks again
    second = markers.update([1.25, 1.5], [0.061, 0.04])
    assert second == [(1_500_000_000, {"lateral_velocity_mps": 0.04, "peak": 2})]
    assert markers.update([], []) == []  # a new event, no peak yet
    again = markers.update([2.0], [-0.05])  # the next event's first peak
    assert again == [(2_000_000_000, {"lateral_velocity_mps": -0.05, "peak": 1})]
    with pytest.raises(ValueError, match="2 peak times for 1"):
        markers.update([1.0, 2.0], [0.1])


def test_the_rest_band_is_the_peak_counters():
    settings = PeakCounterSettings()  # rest_fraction 0.15, rest_min_mps 0.005, min_peak 0.025
    band = rest_band([0.06, 0.02], settings)  # r = 0.15 * 0.06 = 0.009 > 0.005
    assert band["upper_mps"] == pytest.approx(0.009, rel=1e-12)
    assert band["lower_mps"] == pytest.approx(-0.009, rel=1e-12)
    assert band["event_threshold_mps"] == 0.025
    assert rest_band([-0.02], settings)["upper_mps"] == 0.005  # 0.003 is below rest_min_mps
    assert rest_band([], settings)["upper_mps"] == 0.005


def test_the_climbing_wheels_lv_is_taken_and_the_limit_added_once_known():
    assert climbing_lv(0.8, 0.1, 1, None) == {"lv": 0.8, "wheel": "left"}
    assert climbing_lv(0.8, 0.1, 2, 1.2) == {"lv": 0.1, "wheel": "right", "quasisteady_limit": 1.2}
    assert climbing_lv(0.3, 0.4, 0, None)["lv"] == 0.4  # none climbing: the larger
    with pytest.raises(ValueError, match="climbing_wheel 3"):
        climbing_lv(0.1, 0.1, 3, None)


def test_the_campaign_course_counts_runs_and_carries_decisions():
    track = CampaignTrack()

    def feed(**event) -> dict:
        return track.update(json.dumps(event))

    assert feed(event="next_speed", speed_mps=2.0, run_id="c-01-2mps") == {
        "event": "next_speed", "run": 0, "speed_mps": 2.0, "run_id": "c-01-2mps"}  # fmt: skip
    assert feed(event="start_run", speed_mps=2.0, run_id="c-01-2mps")["run"] == 1
    done = feed(event="run_done", speed_mps=2.0, run_id="c-01-2mps", decision="CONTINUE",
                reason="one peak")  # fmt: skip
    assert (done["run"], done["decision"], done["reason"]) == (1, "CONTINUE", "one peak")
    assert feed(event="start_run", speed_mps=3.0)["run"] == 2
    stop = feed(event="stop", kind="FAIL_SAFE", reason="alarm stale")
    assert (stop["decision"], stop["run"]) == ("FAIL_SAFE", 2)
    for bad, match in (("not json", "not JSON"), ("[1]", "no event"), ('{"x": 1}', "no event")):
        with pytest.raises(ValueError, match=match):
            track.update(bad)


def test_every_derived_field_is_in_its_schema():
    samples = {
        "/wheelclimb/view/peaks": PeakMarkers().update([1.0], [0.1])[0][1],
        "/wheelclimb/view/rest_band": rest_band([0.1], PeakCounterSettings()),
        "/wheelclimb/view/climbing_lv": climbing_lv(0.5, 0.2, 1, 1.1),
        "/wheelclimb/view/campaign": CampaignTrack().update(
            json.dumps(
                {
                    "event": "run_done",
                    "speed_mps": 2.0,
                    "run_id": "r",
                    "decision": "LIMIT",
                    "reason": "double peak",
                }
            )
        ),
    }
    assert sorted(samples) == sorted(SCHEMAS)
    for topic, message in samples.items():
        assert set(message) == set(SCHEMAS[topic]["properties"]), topic


def test_what_is_sent_is_strict_json_without_the_fields_that_are_not_finite():
    nan, inf = float("nan"), float("inf")
    # criteria_node publishes quasisteady_limit = NaN when it has no parameters
    assert strict_json(encode(climbing_lv(0.1, 0.05, 1, nan))) == {"lv": 0.1, "wheel": "left"}
    assert strict_json(encode(climbing_lv(nan, 0.05, 1, 1.2))) == {
        "wheel": "left", "quasisteady_limit": 1.2}  # fmt: skip
    marker = PeakMarkers().update([1.0], [inf])[0][1]
    assert strict_json(encode(marker)) == {"peak": 1}
    band = strict_json(encode(rest_band([nan], PeakCounterSettings())))
    assert band == {"event_threshold_mps": 0.025}  # max(NaN, r_min) is NaN: no band drawn
    course = CampaignTrack().update('{"event": "next_speed", "speed_mps": NaN, "run_id": "r"}')
    assert strict_json(encode(course)) == {"event": "next_speed", "run": 0, "run_id": "r"}
    assert strict_json(encode({"a": 1, "b": "x", "c": 2.5})) == {"a": 1, "b": "x", "c": 2.5}


def test_a_follower_that_raises_is_reported_and_the_next_message_goes_on():
    markers, reports = PeakMarkers(), []
    follow = guarded(markers.update, reports.append)
    follow([1.0, 2.0], [0.1])  # lengths differ: PeakMarkers raises ValueError
    follow([1.0], [0.1])
    assert reports == ["ValueError: 2 peak times for 1 velocities"]
    assert markers.update([1.0, 2.0], [0.1, 0.2]) == [
        (2_000_000_000, {"lateral_velocity_mps": 0.2, "peak": 2})]  # fmt: skip
