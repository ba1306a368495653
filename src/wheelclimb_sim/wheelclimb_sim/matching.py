"""Waiting for DDS to match subscribers, without ROS: "matched and held".

A publisher's samples reach only the subscriptions DDS has matched with it when they go out, and a
node's endpoints are discovered one by one, so a wait ends when every topic has the subscribers
the graph knows of (at least a minimum) matched with this publisher and that has not changed for
:data:`HOLD_S`. Used by the bag player before playing and by rig_node before its first run.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

#: How long the matched counts must stay the same before the wait ends [s].
HOLD_S = 1.0


def matched_counts(endpoints: Iterable[tuple[int, int, int]]) -> tuple[int, ...] | None:
    """The subscriptions known per topic when, for each ``(known, matched, minimum)``, at least
    ``minimum`` are known in the graph and every known one is matched; else None."""
    counts = []
    for known, matched, minimum in endpoints:
        if known < minimum or matched < known:
            return None
        counts.append(known)
    return tuple(counts)


def wait_matched_and_held(
    poll: Callable[[], tuple[int, ...] | None],
    step: Callable[[], bool],
    timeout_s: float,
    hold_s: float = HOLD_S,
    now: Callable[[], float] = time.monotonic,
) -> bool:
    """Alternate ``poll()`` (counts, or None while not matched) and ``step()`` (spin or sleep a
    little; False: give up) until ``poll`` has returned the same counts for ``hold_s``.

    Returns:
        True when matched and held; False when ``timeout_s`` passed or ``step`` gave up first.
    """
    deadline = now() + timeout_s
    since, counts = now(), None
    while now() < deadline:
        current = poll()
        if current is None or current != counts:
            since, counts = now(), current
        elif now() - since >= hold_s:
            return True
        if not step():
            return False
    return False
