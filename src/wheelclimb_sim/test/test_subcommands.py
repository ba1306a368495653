"""Every subcommand's help shows its options' defaults, once."""

from __future__ import annotations

import argparse

from wheelclimb_sim.subcommands import DefaultsHelpFormatter


def help_of(*arguments: tuple[str, dict]) -> str:
    parser = argparse.ArgumentParser(prog="x", formatter_class=DefaultsHelpFormatter)
    for name, options in arguments:
        parser.add_argument(name, **options)
    return " ".join(parser.format_help().split())  # one line: wrapping aside


def test_a_default_is_shown():
    assert "pace [-] (default: 1.5)" in help_of(("--rate", {"default": 1.5, "help": "pace [-]"}))


def test_nothing_to_show_for_none_false_or_empty():
    text = help_of(
        ("--speed-mps", {"help": "speed; absent: the set's"}),
        ("--json", {"action": "store_true", "help": "JSON"}),
        ("--run-id", {"default": "", "help": "empty: the rig names it"}),
    )
    assert "(default" not in text


def test_a_text_that_names_its_default_is_left_alone():
    text = help_of(
        ("--model", {"default": "rigid", "help": "elastic or rigid; default rigid"}),
        ("--cut", {"default": 0.2, "help": "cut-off (default 0.2: rig)"}),
        ("--step", {"default": 0.25, "help": "default 0.2 is not this one"}),
    )
    assert "(default: rigid)" not in text and "(default: 0.2)" not in text
    assert "(default: 0.25)" in text  # "default 0.2" named another value
