"""A command line built from the subcommand modules of a package.

Each module in the given package that defines ``register(subparsers)`` adds one subcommand; the
parser it registers sets ``func`` (called with the parsed namespace, returning an exit code).
Every ``wheelclimb-*`` command uses this, so a new subcommand is a new module; every option's
help shows its default (:class:`DefaultsHelpFormatter`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import re
import sys
from collections.abc import Sequence
from types import ModuleType


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help that ends each option's text with its default, unless the default is None, False or
    empty (nothing to show: the text says what then) or the text names it already ("default
    rigid", "%(default)s")."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        default = action.default
        if default is None or default is False or default == "":
            return action.help
        named = rf"\bdefault:? {re.escape(str(default))}(?![\w.])"
        if action.help and re.search(named, action.help):
            return action.help
        return super()._get_help_string(action)


class _DefaultsParser(argparse.ArgumentParser):
    """A subcommand's parser: its own formatter (raw description or not), defaults shown."""

    def __init__(self, *args, formatter_class=argparse.HelpFormatter, **kwargs) -> None:
        shown = type(formatter_class.__name__, (DefaultsHelpFormatter, formatter_class), {})
        super().__init__(*args, formatter_class=shown, **kwargs)


def build_parser(package: ModuleType, prog: str, description: str) -> argparse.ArgumentParser:
    """Parser with one subcommand per module of ``package`` that has ``register``; every
    option's help shows its default."""
    parser = argparse.ArgumentParser(prog=prog, description=description)
    subparsers = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_DefaultsParser
    )
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(subparsers)
    return parser


#: Exit code after the reader of stdout went away (a shell's for a process ended by SIGPIPE).
BROKEN_PIPE_EXIT = 128 + 13


def run(package: ModuleType, prog: str, description: str, argv: Sequence[str] | None) -> int:
    """Parse ``argv`` and run the chosen subcommand; errors go to stderr with exit code 2.

    A closed stdout (``... | head``) ends the command quietly with :data:`BROKEN_PIPE_EXIT`.
    """
    try:
        try:
            return _run(package, prog, description, argv)
        finally:
            sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
    except BrokenPipeError:
        # Python's advice (signal module, "Note on SIGPIPE"): no more writes to the closed pipe.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return BROKEN_PIPE_EXIT


def _run(package: ModuleType, prog: str, description: str, argv: Sequence[str] | None) -> int:
    args = build_parser(package, prog, description).parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:
        raise
    except (ValueError, OSError) as error:
        print(f"{prog} {args.command}: error: {error}", file=sys.stderr)
        return 2
