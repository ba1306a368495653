"""Derailment alarm from the peaks of the wheelset lateral velocity (report 4.6, Fig. 4.16).

The report's reading of the high-pass filtered, integrated lateral acceleration: "At initial flange
contact, the rapid increase in contact angle rapidly decelerates the wheelset in the lateral
direction, resulting in the first peak. In a nonderailment the velocity returns to zero [...] with
only a single peak. In marginal and complete derailments the velocity does not return to zero
after the first peak. In complete derailments [...] the wheelset again accelerates [...] until the
wheelset leaves the track. In marginal derailments the lateral forces [...] reverse direction
before the complete derailment [...]. This last second rescue causes the second peak."

:class:`PeakCounter` turns that into the states of wheelclimb_msgs/DerailmentAlarm. It works on
``x = s v``: the velocity signed so that the event's first excursion is positive (``s = +1`` for
motion to the left, REP-103 +y; ``-1`` to the right), so a wheel climbing either rail reads the
same. Every threshold after the first is a fraction of the first peak ``p1``: peaks are counted,
no calibrated velocity limit is needed, and the same settings serve the rig and full scale.

- NORMAL: no event. An event starts when ``|v| >= min_peak_mps`` (the minimum event size: noise
  and track irregularities that move the wheelset less are ignored); its sign is ``s``.
- The first peak is the largest ``x`` before ``x`` falls ``peak_drop_fraction p1`` below it
  (hysteresis against noise on the crest) within ``first_drop_s`` of it (the flange impact is a
  rapid deceleration; a slow decline is not one): FLANGE_CONTACT.
- Returned to rest: ``x`` stays below the rest level ``r = max(rest_fraction p1, rest_min_mps)``
  for ``rest_hold_s`` (longer than the ~22 ms pause at flange contact of a derailing wheel,
  report 3.4.2), or reverses to ``x <= -r`` (rebound from the flange). After one peak:
  SINGLE_PEAK.
- Rising again: before the velocity has returned to rest, ``x`` climbs ``rise_fraction p1``
  above its lowest value since the last peak and above ``r``: CLIMBING.
- Not returning: after the first peak, ``x >= moving_fraction p1`` for ``moving_hold_s``:
  CLIMBING (the wheel keeps moving toward the flange at a steady speed).
- Growing: while climbing, ``x >= derailing_fraction p1``: DERAILING.
- A peak while climbing (``x`` falls ``peak_drop_fraction`` below the climb's crest) is the
  second (third...) peak; the velocity then returning to rest gives MARGINAL if one of these
  reached ``second_peak_fraction p1``, else SINGLE_PEAK; rising again gives CLIMBING again.

SINGLE_PEAK and MARGINAL stay until the next event's first peak, and so do their peaks
(:attr:`PeakCounter.peaks` is always the peaks of the event the state describes: none for
NORMAL, one or more otherwise, two or more for MARGINAL). After SINGLE_PEAK a new event
may start at once (a wheelset rebounding from one flange onto the other, or back onto the same
one, makes a new flange contact); after MARGINAL only once ``|v|`` has stayed below the rest
level ``r`` for ``rearm_s``, so the return stroke of a rescued wheelset is not a new event.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import IntEnum


class AlarmState(IntEnum):
    """The states of wheelclimb_msgs/DerailmentAlarm (same numbers)."""

    NORMAL = 0
    FLANGE_CONTACT = 1
    SINGLE_PEAK = 2
    CLIMBING = 3
    MARGINAL = 4
    DERAILING = 5
    STALE = 6


@dataclass(frozen=True)
class Peak:
    """One lateral-velocity peak: its stamp [s] and signed velocity (REP-103 y) [m/s]."""

    t_s: float
    lateral_velocity_mps: float


@dataclass(frozen=True)
class PeakCounterSettings:
    """Thresholds of :class:`PeakCounter` (module docstring for their roles).

    min_peak_mps: minimum event size [m/s]; 25 mm/s is 19 times the velocity noise of the rig's
        0.05 m/s^2 accelerometer noise through the 0.2 Hz estimator (1.3 mm/s std), above the
        ~10-20 mm/s of the wheelset rattling against the near flange at -3 deg yaw in the
        simulated rig (it gave false double peaks at 15 and 20 mm/s, validate_alarm.py), and
        about half the 40-70 mm/s flange-contact velocity of the rig's Process B runs.
    peak_drop_fraction: fall below a crest, as a fraction of it, that confirms a peak [-].
    first_drop_s: the first peak's fall must come within this time of its crest [s]: at flange
        contact "the rapid increase in contact angle rapidly decelerates the wheelset" (4.6), in
        ~10-20 ms on the rig (3.4.2); a slower decline (the force released before contact, the
        wheelset coasting) is no flange contact and its crest is forgotten.
    rest_fraction: rest band, as a fraction of the first peak [-].
    rest_min_mps: the rest band is at least this wide [m/s]: 4 times the rig's 1.3 mm/s
        velocity noise, so noise on a small event does not read as motion.
    rest_hold_s: time in the rest band that counts as returned to rest [s]; three times the
        report's ~22 ms flange-contact pause, so a derailing wheel's pause is not read as rest
        (45 ms missed slow climbs in the simulated rig, validate_alarm.py).
    rise_fraction: rise above the lowest velocity since the last peak, as a fraction of the first
        peak, that counts as rising again [-]; the velocity must also be above the rest band
        (moving toward the flange again, not an oscillation after a rebound).
    moving_fraction, moving_hold_s: after the first peak, a velocity still at or above
        ``moving_fraction p1`` for ``moving_hold_s`` has not returned: CLIMBING [-], [s]. The
        impact of a nonderailment stops the wheelset within ~20 ms (3.4.2); a wheel climbing the
        flange keeps moving. 20 ms: the simulated rig's forced derailments reach the flange tip
        30-60 ms after contact (40 ms missed 20 more of them, validate_alarm.py).
    second_peak_fraction: a return after later peaks is MARGINAL only if one of them reached
        this fraction of the first [-], else SINGLE_PEAK. 0.35: an irregularity-only run of the
        simulated rig (no climb past the maximum contact angle) had a 0.29 p1 second crest and
        raised MARGINAL without it (validate_alarm.py); the report's double peaks are of like
        height (Fig. 4.16).
    derailing_fraction: climbing velocity, as a multiple of the first peak, that counts as
        growing into a derailment [-]: 1, faster than at flange contact.
    rearm_s: rest needed after an event before a new one can begin [s].
    """

    min_peak_mps: float = 0.025
    peak_drop_fraction: float = 0.2
    first_drop_s: float = 0.03
    rest_fraction: float = 0.15
    rest_min_mps: float = 0.005
    rest_hold_s: float = 0.07
    rise_fraction: float = 0.15
    moving_fraction: float = 0.3
    moving_hold_s: float = 0.02
    derailing_fraction: float = 1.0
    second_peak_fraction: float = 0.35
    rearm_s: float = 0.1

    def __post_init__(self) -> None:
        positive = (
            "min_peak_mps", "first_drop_s", "rest_min_mps", "rest_hold_s", "moving_hold_s",
            "rearm_s",
        )  # fmt: skip
        for name in (*positive, "derailing_fraction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and positive, got {value}")
        fractions = (
            "peak_drop_fraction", "rest_fraction", "rise_fraction", "moving_fraction",
            "second_peak_fraction",
        )  # fmt: skip
        for name in fractions:
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 < value < 1.0):
                raise ValueError(f"{name} must be a fraction between 0 and 1, got {value}")
        if self.rest_fraction >= 1.0 - self.peak_drop_fraction:
            raise ValueError(
                f"rest_fraction ({self.rest_fraction}) must lie below the peak confirmation level "
                f"1 - peak_drop_fraction ({1.0 - self.peak_drop_fraction:g}): a peak must be "
                "confirmed before the velocity can be at rest"
            )


def _side(direction: int) -> str:
    return "left" if direction > 0 else "right"


class PeakCounter:
    """The alarm state machine, one velocity sample at a time (see the module docstring)."""

    def __init__(self, settings: PeakCounterSettings | None = None) -> None:
        self.settings = settings or PeakCounterSettings()
        self.reset()

    def reset(self) -> None:
        """Back to NORMAL with no event and no history (after a restart of the input)."""
        self.state = AlarmState.NORMAL
        self.reason = "no flange event"
        self.peaks: list[Peak] = []  # of the event the state describes
        self._event_peaks: list[Peak] = []  # of the event being tracked
        self.confirmed = 0  # peaks confirmed since the reset
        self.direction = 0  # +1 left, -1 right, 0 before the first event
        self._first_peak = 0.0  # p1 of the current or last event [m/s], x scale
        self._crest = 0.0  # largest x since the event's last valley
        self._crest_t_s = 0.0
        self._valley = 0.0  # smallest x since the last confirmed peak
        self._rising = False  # tracking a crest (before its peak is confirmed)
        self._recent: deque[tuple[float, float]] = deque()  # (t_s, x) of the last first_drop_s
        self._rest_since_s: float | None = None
        self._moving_since_s: float | None = None
        self._armed = True  # a new event may start
        self._rearm_since_s: float | None = None
        self._in_event = False

    @property
    def peak_count(self) -> int:
        """Peaks of the event the state describes (the last one until a new one's first peak)."""
        return len(self.peaks)

    def update(self, t_s: float, lateral_velocity_mps: float) -> AlarmState:
        """Feed one velocity sample [m/s] stamped ``t_s`` [s]; the state after it."""
        if not (math.isfinite(t_s) and math.isfinite(lateral_velocity_mps)):
            raise ValueError(
                f"peak counter needs finite samples, got t_s={t_s}, v={lateral_velocity_mps}"
            )
        if self._in_event:
            self._track_event(t_s, self.direction * lateral_velocity_mps)
        else:
            self._wait_for_event(t_s, lateral_velocity_mps)
        return self.state

    def _wait_for_event(self, t_s: float, velocity_mps: float) -> None:
        settings = self.settings
        if not self._armed:  # after an event: rest for rearm_s before the next
            if abs(velocity_mps) >= self._rest_level:
                self._rearm_since_s = None
                return
            if self._rearm_since_s is None:
                self._rearm_since_s = t_s
            if t_s - self._rearm_since_s < settings.rearm_s:
                return
            self._armed = True
        if abs(velocity_mps) < settings.min_peak_mps:
            return
        self._in_event = True
        self.direction = 1 if velocity_mps > 0.0 else -1
        self._event_peaks = []
        self._first_peak = 0.0
        self._crest = abs(velocity_mps)
        self._crest_t_s = t_s
        self._recent.clear()
        self._rising = True

    def _track_event(self, t_s: float, x: float) -> None:
        settings = self.settings
        if self._rising and not self._event_peaks:
            self._track_first_crest(t_s, x)
            return
        if self._rising:
            self._follow_crest(t_s, x)
            return
        self._valley = min(self._valley, x)
        rise_level = max(self._valley + settings.rise_fraction * self._first_peak, self._rest_level)
        if x >= rise_level:
            self._rising = True
            self._crest, self._crest_t_s = x, t_s
            self._rest_since_s = None
            if self.state != AlarmState.DERAILING:
                self._set(
                    AlarmState.CLIMBING,
                    f"lateral velocity rising again after peak {len(self._event_peaks)} without "
                    "returning to rest: wheel climbing",
                )
            self._check_growth(x)
            return
        self._check_no_return(t_s, x)
        self._check_rest(t_s, x)

    def _follow_crest(self, t_s: float, x: float) -> bool:
        """Follow a crest; at the drop confirm it as a peak (then True)."""
        if x > self._crest:
            self._crest, self._crest_t_s = x, t_s
            self._check_growth(x)
            return False
        if x > (1.0 - self.settings.peak_drop_fraction) * self._crest:
            return False
        self._confirm_peak()
        self._valley = x
        self._rest_since_s = None
        self._check_rest(t_s, x)
        return True

    def _check_no_return(self, t_s: float, x: float) -> None:
        """After the first peak: still moving toward the flange for ``moving_hold_s``."""
        settings = self.settings
        if (
            self.state != AlarmState.FLANGE_CONTACT
            or x < settings.moving_fraction * self._first_peak
        ):
            self._moving_since_s = None
            return
        if self._moving_since_s is None:
            self._moving_since_s = t_s
        if t_s - self._moving_since_s >= settings.moving_hold_s:
            self._set(
                AlarmState.CLIMBING,
                f"lateral velocity did not return after the first peak: "
                f"{x / self._first_peak:.2g} x the peak {settings.moving_hold_s * 1e3:.0f} ms on, "
                "wheel climbing",
            )

    def _track_first_crest(self, t_s: float, x: float) -> None:
        """The flange impact: a crest followed within ``first_drop_s`` by the drop."""
        settings = self.settings
        recent = self._recent
        recent.append((t_s, x))
        while t_s - recent[0][0] > settings.first_drop_s:
            recent.popleft()
        if self._follow_crest(t_s, x):
            return
        if t_s - self._crest_t_s > settings.first_drop_s:  # a slow decline: no impact yet
            self._crest_t_s, self._crest = max(recent, key=lambda sample: sample[1])
            if self._crest < settings.min_peak_mps:  # the motion faded out without contact
                self._in_event = False

    @property
    def _rest_level(self) -> float:
        return max(self.settings.rest_fraction * self._first_peak, self.settings.rest_min_mps)

    def _check_growth(self, x: float) -> None:
        if self.state == AlarmState.CLIMBING and x >= self.settings.derailing_fraction * (
            self._first_peak
        ):
            self._set(
                AlarmState.DERAILING,
                f"climbing lateral velocity reached {x:.3g} m/s, "
                f"{x / self._first_peak:.2g} x the first peak: derailing",
            )

    def _confirm_peak(self) -> None:
        self._rising = False
        self._event_peaks.append(Peak(self._crest_t_s, self.direction * self._crest))
        self.confirmed += 1
        if len(self._event_peaks) == 1:
            self.peaks = self._event_peaks  # the state now describes this event
            self._first_peak = self._crest
            self._set(
                AlarmState.FLANGE_CONTACT,
                f"first lateral-velocity peak {self._crest:.3g} m/s to the {_side(self.direction)}"
                f" at {self._crest_t_s:.3f} s: flange contact",
            )

    def _check_rest(self, t_s: float, x: float) -> None:
        settings = self.settings
        rest_level = self._rest_level
        if x >= rest_level:
            self._rest_since_s = None
            return
        if self._rest_since_s is None:
            self._rest_since_s = t_s
        if x > -rest_level and t_s - self._rest_since_s < settings.rest_hold_s:
            return
        self._in_event = False
        self._rearm_since_s = None
        # After a rescue the return stroke is no new event: rest first. After a single peak the
        # wheelset may rebound onto the other flange at once: a new flange contact.
        later = [abs(p.lateral_velocity_mps) for p in self.peaks[1:]]
        double = bool(later) and max(later) >= settings.second_peak_fraction * self._first_peak
        self._armed = not double
        if not double:
            self._set(
                AlarmState.SINGLE_PEAK,
                "lateral velocity returned to rest after one peak"
                + (" (later ones below second_peak_fraction)" if later else "")
                + ": nonderailment",
            )
        else:
            self._set(
                AlarmState.MARGINAL,
                f"lateral velocity returned to rest after {self.peak_count} peaks: "
                "marginal derailment (double peak)",
            )

    def _set(self, state: AlarmState, reason: str) -> None:
        self.state = state
        self.reason = reason
