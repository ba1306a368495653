"""Every shipped bag played one after another into one long-running diagnostics_node, at rates 1
and 4, many tries (issue 20): how many tries gave ``wheelclimb-diag detect --bag``'s transitions.

    . ./env.sh && python src/wheelclimb_bag/benchmarks/play_repeat.py [--tries 20] [--two-hosts]

Starts ONE diagnostics_node and a listener of its alarm and /diagnostics (test/long_running.py,
which defines what a try must give), then, ``--tries`` times, plays each bag of bags/ at each
rate with ``wheelclimb-bag play`` (a new process each play, waiting for its subscriber, as a
user would run it). ``--two-hosts`` (root): the node and the listener in the control car's
network namespace, the player in the train's (test/two_hosts.py; removed at the end, also on
failure). Prints, per bag and rate, "k of N tries gave detect --bag's transitions", why each
failed try failed, and the plays' mean wall time.
"""

from __future__ import annotations

import argparse
import os
import random
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "test"))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(101, 200)))

import two_hosts  # noqa: E402
from long_running import BAGS, LongRunning  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tries", type=int, default=20, help="plays of each bag at each rate")
    parser.add_argument("--rates", type=float, nargs="+", default=[1.0, 4.0])
    parser.add_argument("--two-hosts", action="store_true", help="across two namespaces (root)")
    args = parser.parse_args()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    hosts = None
    if args.two_hosts:
        why = two_hosts.unavailable()
        if why is not None:
            print(f"play_repeat: {why}", file=sys.stderr)
            return 2
        hosts = two_hosts.HostPair(env)
    cases = [(bag, rate) for bag in BAGS for rate in args.rates]
    failures: dict[tuple, list[str]] = {case: [] for case in cases}
    started = time.monotonic()
    try:
        setup = LongRunning(env, hosts)
        try:
            for attempt in range(args.tries):
                for bag, rate in cases:
                    why = setup.play(bag, rate)
                    print(f"try {attempt + 1} {bag.name} rate {rate:g}: "
                          f"{'ok' if why is None else 'FAILED'}", flush=True)  # fmt: skip
                    if why is not None:
                        failures[bag, rate].append(why)
                        print(f"try {attempt + 1} {bag.name} rate {rate:g}: {why}", flush=True)
                failed = sum(map(len, failures.values()))
                print(f"try {attempt + 1} of {args.tries} done: {failed} failed plays so far",
                      flush=True)  # fmt: skip
        finally:
            setup.close()
    finally:
        if hosts is not None:
            hosts.remove()
    plays = args.tries * len(cases)
    where = "across two namespaces" if hosts else "on one host"
    print(f"\n{plays} plays into one diagnostics_node {where}, "
          f"{(time.monotonic() - started) / plays:.2f} s each on average")  # fmt: skip
    for bag, rate in cases:
        good = args.tries - len(failures[bag, rate])
        print(f"{bag.name:22s} rate {rate:g}: {good} of {args.tries} tries gave "
              "detect --bag's transitions")  # fmt: skip
    return 0 if not any(failures.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
