"""``wheelclimb-bag play BAG``: publish a bag at its recorded timing (the ``bag_player`` node).

The options of ``ros2 bag play`` that matter here; the node's parameters carry the same values
(``ros2 run wheelclimb_bag bag_player --ros-args -p bag:=BAG -p rate:=5.0``).

Unlike ``ros2 bag play``, it waits before the first message until each played topic that a
wheelclimb node consumes (/wheelclimb/imu, /wheelclimb/wheel_forces; every topic when the bag has
neither) has ``--wait-for-subscribers`` subscribers (default 1), at most
``--wait-for-subscribers-timeout`` seconds, says so on stderr and reports the subscribers
reached per topic; ``--no-wait-for-subscribers`` publishes at once, as ``ros2 bag play`` does.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from wheelclimb_bag.reading.playback import PlayOptions, play_topics
from wheelclimb_bag.reading.source import BagSource

DEFAULT_CLOCK_HZ = 40.0  # ros2 bag play --clock without a value


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "play",
        help="publish a bag at its recorded timing (as ros2 bag play)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("bag", type=Path, help="bag directory (or one .mcap / .db3 file)")
    parser.add_argument("-r", "--rate", type=float, default=1.0, help="playback rate (> 0)")
    parser.add_argument("-l", "--loop", action="store_true", help="play again at the end")
    parser.add_argument(
        "--start-offset", type=float, default=0.0, help="start this far into the bag [s]"
    )
    parser.add_argument("-d", "--delay", type=float, default=0.0, help="wait before playing [s]")
    parser.add_argument("-p", "--start-paused", action="store_true", help="start paused")
    parser.add_argument(
        "--playback-duration", type=float, default=0.0, help="play this much bag time [s]"
    )
    parser.add_argument(
        "--topics", nargs="+", default=(), metavar="TOPIC",
        help="topics to play (names or regular expressions matched in full)",
    )  # fmt: skip
    parser.add_argument(
        "-x", "--exclude", default="", metavar="REGEX", help="topics not to play (regex)"
    )
    parser.add_argument(
        "--remap", "-m", nargs="+", default=(), metavar="FROM:=TO", help="topic remappings"
    )
    parser.add_argument(
        "--clock", nargs="?", type=float, const=DEFAULT_CLOCK_HZ, default=0.0, metavar="HZ",
        help=f"publish /clock from bag time (default {DEFAULT_CLOCK_HZ:g} Hz when given)",
    )  # fmt: skip
    parser.add_argument(
        "--qos-profile-overrides-path", default="", metavar="YAML", help="QoS overrides"
    )
    parser.add_argument(
        "--read-ahead-queue-size", type=int, default=1000, help="messages read ahead"
    )
    defaults = PlayOptions()
    parser.add_argument(
        "--wait-for-subscribers", type=int, default=defaults.wait_for_subscribers, metavar="N",
        help="subscribers to wait for on each consumed topic before playing (default "
        f"{defaults.wait_for_subscribers}; 0: none)",
    )  # fmt: skip
    parser.add_argument(
        "--no-wait-for-subscribers", dest="wait_for_subscribers", action="store_const", const=0,
        help="publish at once, as ros2 bag play does",
    )  # fmt: skip
    parser.add_argument(
        "--wait-for-subscribers-timeout", type=float, metavar="S",
        default=defaults.wait_for_subscribers_timeout_s,
        help="longest wait for them, then play anyway [s]",
    )  # fmt: skip
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    options = PlayOptions(
        rate=args.rate,
        loop=args.loop,
        start_offset_s=args.start_offset,
        delay_s=args.delay,
        start_paused=args.start_paused,
        playback_duration_s=args.playback_duration,
        topics=tuple(args.topics),
        exclude=args.exclude,
        remap=tuple(args.remap),
        clock_hz=args.clock,
        qos_profile_overrides_path=args.qos_profile_overrides_path,
        read_ahead_queue_size=args.read_ahead_queue_size,
        wait_for_subscribers=args.wait_for_subscribers,
        wait_for_subscribers_timeout_s=args.wait_for_subscribers_timeout,
    )
    source = BagSource(args.bag)  # a bad bag or topic choice is said before ROS starts
    try:
        play_topics(source, options)
    finally:
        source.close()
    from wheelclimb_bag.ros.player_node import play

    return play(str(args.bag), options, args=[])
