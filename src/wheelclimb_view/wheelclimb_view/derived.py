"""Plottable channels the live view derives from the bridged messages, without ROS.

Foxglove plots fields against log time; what the test engineer wants to see is not always a
field at the right time: a counted peak belongs at its own stamp, the rest band is the peak
counter's ``r = max(rest_fraction p1, rest_min_mps)``, the climbing wheel's L/V is one of two
fields, and the campaign's speed, run and decision are inside JSON text. Each derived message is
a dict (JSON, described by :data:`SCHEMAS`) with its log time [ns], sent as :func:`encode` writes
it: strict JSON, a field whose number is not finite left out (Foxglove's plots skip a missing
field; NaN is not JSON and a client's parser refuses the whole message).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence

from wheelclimb_diag.peak_counter import PeakCounterSettings

from wheelclimb_view.channels import NS

PEAKS_TOPIC = "/wheelclimb/view/peaks"
REST_BAND_TOPIC = "/wheelclimb/view/rest_band"
CLIMBING_LV_TOPIC = "/wheelclimb/view/climbing_lv"
CAMPAIGN_TOPIC = "/wheelclimb/view/campaign"
#: WheelRailForces.climbing_wheel -> name
WHEELS = {0: "none", 1: "left", 2: "right"}


def _object(**properties: str) -> dict:
    return {"type": "object", "properties": {k: {"type": v} for k, v in properties.items()}}


#: topic -> JSON schema of its messages
SCHEMAS = {
    PEAKS_TOPIC: _object(lateral_velocity_mps="number", peak="integer"),
    REST_BAND_TOPIC: _object(upper_mps="number", lower_mps="number", event_threshold_mps="number"),
    CLIMBING_LV_TOPIC: _object(lv="number", wheel="string", quasisteady_limit="number"),
    CAMPAIGN_TOPIC: _object(event="string", speed_mps="number", run="integer", run_id="string",
                            decision="string", reason="string"),
}  # fmt: skip


def encode(message: dict) -> bytes:
    """``message`` as strict JSON (UTF-8), each field whose value is a float that is not finite
    (NaN, +-inf) left out."""
    kept = {
        key: value
        for key, value in message.items()
        if not (isinstance(value, float) and not math.isfinite(value))
    }
    return json.dumps(kept, allow_nan=False).encode()


def guarded(follow: Callable[..., None], report: Callable[[str], None]) -> Callable[..., None]:
    """``follow`` that hands any exception it raises to ``report`` (one line) instead of raising:
    a message the view cannot derive from must not end the view."""

    def call(*args) -> None:
        try:
            follow(*args)
        except Exception as error:  # whatever one message does, the view goes on
            report(f"{type(error).__name__}: {error}")

    return call


class PeakMarkers:
    """Each counted peak once, at its own stamp, from the alarms' peak lists."""

    def __init__(self) -> None:
        self._sent: tuple[float, ...] = ()

    def update(
        self, times_s: Sequence[float], velocities_mps: Sequence[float]
    ) -> list[tuple[int, dict]]:
        """(log time [ns], marker) of the peaks of this alarm not marked yet; a list that does
        not continue the last one is a new event. ValueError when the lengths differ."""
        if len(times_s) != len(velocities_mps):
            raise ValueError(f"{len(times_s)} peak times for {len(velocities_mps)} velocities")
        times = tuple(times_s)
        known = self._sent if times[: len(self._sent)] == self._sent else ()
        self._sent = times
        return [
            (round(t * NS), {"lateral_velocity_mps": v, "peak": i + 1})
            for i, (t, v) in enumerate(zip(times, velocities_mps, strict=True))
            if i >= len(known)
        ]


def rest_band(velocities_mps: Sequence[float], settings: PeakCounterSettings) -> dict:
    """The rest band of the event whose peaks are ``velocities_mps`` (none yet: its narrowest,
    ``rest_min_mps``), and the event threshold ``min_peak_mps``."""
    first = abs(velocities_mps[0]) if velocities_mps else 0.0
    r = max(settings.rest_fraction * first, settings.rest_min_mps)
    return {"upper_mps": r, "lower_mps": -r, "event_threshold_mps": settings.min_peak_mps}


def climbing_lv(
    left_lv: float, right_lv: float, climbing_wheel: int, quasisteady_limit: float | None
) -> dict:
    """The climbing wheel's L/V (the larger when none climbs) and the latest quasisteady limit
    scored (omitted before the first pulse, and when it is not finite: criteria_node publishes
    NaN when it has no parameters). ValueError for an unknown wheel code."""
    if climbing_wheel not in WHEELS:
        raise ValueError(f"climbing_wheel {climbing_wheel} is not one of {sorted(WHEELS)}")
    lv = {1: left_lv, 2: right_lv}.get(climbing_wheel, max(left_lv, right_lv))
    out = {"lv": lv, "wheel": WHEELS[climbing_wheel]}
    if quasisteady_limit is not None and math.isfinite(quasisteady_limit):
        out["quasisteady_limit"] = quasisteady_limit
    return out


class CampaignTrack:
    """The campaign's course from its status events: speed, run number, decision."""

    def __init__(self) -> None:
        self.run = 0

    def update(self, text: str) -> dict:
        """The view of one status event (JSON text); ValueError for text that is not an event."""
        try:
            event = json.loads(text)
        except json.JSONDecodeError as error:
            raise ValueError(f"campaign status is not JSON: {error}") from None
        if not isinstance(event, dict) or not isinstance(event.get("event"), str):
            raise ValueError(f"campaign status has no event: {text[:80]!r}")
        if event["event"] == "start_run":
            self.run += 1
        out = {"event": event["event"], "run": self.run}
        for key in ("speed_mps", "run_id", "reason"):
            if key in event:
                out[key] = event[key]
        if "decision" in event or event["event"] == "stop":
            out["decision"] = event.get("decision", event.get("kind", "stop"))
        return out
