"""Before playing, the player waits for the subscribers each topic expects; what it says."""

from __future__ import annotations

from wheelclimb_bag.reading.playback import (
    PlayTopic,
    expected_subscribers,
    reached_line,
    waiting_line,
)


def topics(*names: str) -> list[PlayTopic]:
    """Topics as played, remapped; their QoS plays no part here (None)."""
    return [PlayTopic(n, n.replace("/wheelclimb", "/remapped"), "x/msg/Y", None) for n in names]


def test_topics_with_a_known_consumer_wait_and_the_others_do_not():
    rig = topics("/wheelclimb/imu", "/wheelclimb/state", "/wheelclimb/wheel_forces")
    # By the bag's name of the topic, on the name it is published on.
    wanted = expected_subscribers(rig, 1)
    assert wanted == {"/remapped/imu": 1, "/remapped/state": 0, "/remapped/wheel_forces": 1}
    assert expected_subscribers(rig, 2)["/remapped/imu"] == 2
    assert expected_subscribers(rig, 0) == {}  # as ros2 bag play


def test_a_bag_without_a_known_consumer_waits_on_every_topic():
    other = topics("/a", "/b")
    assert expected_subscribers(other, 1) == {"/a": 1, "/b": 1}


def test_the_lines_name_the_wait_and_the_subscribers_reached_per_topic():
    expected = {"/a": 1, "/b": 2, "/c": 0}
    before = waiting_line(expected, 5.0)
    assert before.startswith("bag_player: waiting up to 5 s for subscribers of /a (1), /b (2) ")
    assert "--no-wait-for-subscribers" in before and "\n" not in before
    done = reached_line({"/a": 1, "/b": 2, "/c": 0}, expected, 1.04, settled=True)
    assert done == "bag_player: after 1.0 s, subscribers /a 1/1, /b 2/2, /c 0 (all there)"
    short = reached_line({"/a": 0, "/b": 3}, expected, 5.0, settled=False)
    assert short.endswith("/a 0/1, /b 3/2 (missing on /a; playing anyway)")


def test_a_wait_that_timed_out_is_not_reported_all_there():
    # The counts reached look complete, but they never held still before the timeout (a
    # subscriber still being matched): the wait's result, not the counts, decides.
    expected = {"/a": 1}
    timed_out = reached_line({"/a": 1}, expected, 5.0, settled=False)
    assert "all there" not in timed_out
    assert timed_out.endswith("/a 1/1 (not all matched and held in time; playing anyway)")


def test_a_wait_ended_by_an_operator_says_which_call_ended_it():
    # bag_player's ~/play_next or ~/resume during the wait starts playback at once.
    ended = reached_line({"/a": 0}, {"/a": 1}, 1.2, settled=False, ended_by="~/play_next")
    assert ended == "bag_player: after 1.2 s, subscribers /a 0/1 (the wait ended by ~/play_next)"
