"""What the diagnostics and criteria nodes report on /diagnostics, without ROS.

Two rules both nodes follow:

- STALE means that nothing at all arrived for the timeout (:func:`silence`). A stream of rejected
  samples (NaN, a wrong frame, time backwards) is not silence: it reports their ERROR or WARN, so
  a broken sensor is never hidden behind "no samples".
- The level of a report is the worst since the previous report, also across the detector or
  scorer being replaced (new parameters): :class:`ScoringSummary` folds a retired
  scorer's level and counts in before the node drops it.
"""

from __future__ import annotations

from wheelclimb_diag.sample_checks import ERROR, OK, WARN

STALE = "STALE"
LEVEL_RANK = {OK: 0, WARN: 1, ERROR: 2, STALE: 3}


def worse(a: str, b: str) -> str:
    """The more serious of two levels."""
    return a if LEVEL_RANK[a] >= LEVEL_RANK[b] else b


#: A STALE alarm is stamped this long after the last sample received [ns]: after all the samples
#: said, before the next one (diagnostics.md, "One time base"); 1 us survives float seconds at
#: epoch stamps (~2.4e-7 s resolution at 1.8e9 s).
STALE_AFTER_NS = 1000


def stale_stamp_ns(last_sample_ns: int | None) -> int:
    """Stamp [ns] of a STALE alarm in the samples' own time: just after the last sample received;
    0 (no time yet, as before any /clock) before any sample."""
    return 0 if last_sample_ns is None else last_sample_ns + STALE_AFTER_NS


def stamp_s(stamp) -> float:
    """builtin_interfaces/Time (``sec``, ``nanosec``) as seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


class LevelWindow:
    """The worst level noted since the last :meth:`take`, with the issue noted at it: a later,
    milder issue never replaces the worst one's in a report (an OK note carries none)."""

    def __init__(self) -> None:
        self.level = OK
        self.issue: str | None = None

    def note(self, level: str, issue: str | None) -> None:
        if issue and level != OK and LEVEL_RANK[level] >= LEVEL_RANK[self.level]:
            self.issue = issue
        self.level = worse(self.level, level)

    def take(self) -> tuple[str, str | None]:
        """(level, issue) of the window; the next window starts empty."""
        window = (self.level, self.issue)
        self.level, self.issue = OK, None
        return window


def silence(last_received_s: float | None, now_s: float, timeout_s: float, what: str) -> str | None:
    """Why the input is STALE (no ``what`` message received for ``timeout_s``), else None.

    ``last_received_s`` is the time of the last message received, whatever its verdict."""
    if last_received_s is None:
        return f"no {what} sample yet"
    silent_s = now_s - last_received_s
    return f"no {what} sample for {silent_s:.3g} s" if silent_s > timeout_s else None


class StreamWatch:
    """The lines a node watching a stream logs when it starts, stops (silent for ``timeout_s``)
    and resumes: each once, times on the caller's steady clock [s]."""

    def __init__(self, what: str, topic: str, timeout_s: float) -> None:
        self.what, self.topic, self.timeout_s = what, topic, timeout_s
        self._last_s: float | None = None
        self._stopped = False

    def received(self, now_s: float) -> str | None:
        """A message came: the line when it is the first, or the first after a stop."""
        line = None
        if self._last_s is None:
            line = f"{self.what} samples on {self.topic}"
        elif self._stopped:
            line = f"{self.what} samples on {self.topic} again after {now_s - self._last_s:.3g} s"
        self._last_s, self._stopped = now_s, False
        return line

    def check(self, now_s: float) -> str | None:
        """The line, once per silence, when none came for ``timeout_s``."""
        if self._last_s is None or self._stopped or now_s - self._last_s <= self.timeout_s:
            return None
        self._stopped = True
        return (
            f"no {self.what} sample on {self.topic} for {self.timeout_s:g} s: waiting for the next"
        )


class ScoringSummary:
    """criteria_node's /diagnostics over every scorer since the node started.

    The node replaces its :class:`~wheelclimb_diag.scoring.PulseScorer` at each accepted
    parameter change; :meth:`retire` keeps the old one's level since the last report, its last
    issue and its counts, so an ERROR just before the change still reaches /diagnostics and the
    counts are the node's totals.
    """

    def __init__(self) -> None:
        self.last_received_s: float | None = None
        self._window = LevelWindow()
        self._last_issue: str | None = None
        self._sample_rate_hz: float | None = None
        self._counts: dict[str, int] = {}

    def received(self, now_s: float) -> None:
        """A forces message arrived (any verdict): the input is not silent."""
        self.last_received_s = now_s

    def _fold(self, diagnostics: dict) -> dict[str, int]:
        """Fold a scorer's level and issue in; return its counts added to the retired ones'."""
        self._window.note(diagnostics["level"], diagnostics["worst_issue"])
        self._last_issue = diagnostics["last_issue"] or self._last_issue
        self._sample_rate_hz = diagnostics["sample_rate_hz"] or self._sample_rate_hz
        counts = {
            key: value
            for key, value in diagnostics.items()
            if key not in ("level", "last_issue", "worst_issue", "sample_rate_hz")
        }
        return {key: self._counts.get(key, 0) + value for key, value in counts.items()}

    def retire(self, scorer) -> None:
        """The node drops ``scorer``: keep what /diagnostics has not reported yet."""
        self._counts = self._fold(scorer.diagnostics(reset_level=True))

    def report(self, scorer, now_s: float, timeout_s: float) -> tuple[str, str, dict]:
        """(level, message, key values) of one status; starts a new reporting window."""
        counts = self._fold(scorer.diagnostics(reset_level=True))
        level, worst_issue = self._window.take()
        silent = silence(self.last_received_s, now_s, timeout_s, "WheelRailForces")
        if silent:
            level, message = STALE, silent
        else:
            message = worst_issue if level != OK and worst_issue else "scoring"
        values = {
            "level": level,
            "last_issue": self._last_issue,
            "sample_rate_hz": self._sample_rate_hz,
            **counts,
        }
        return level, message, values
