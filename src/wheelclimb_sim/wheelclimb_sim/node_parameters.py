"""A node's ROS parameters from one table: declared with descriptors, and listed by ``--help``.

Every wheelclimb node keeps its parameters as a tuple of :class:`ParameterSpec`; this module
declares them (:func:`declare_parameters`, the only function here that imports rclpy) and answers
``-h`` / ``--help`` on the command line with each one's default, range and description, before
rclpy is initialised (:func:`exit_if_help`), so asking for help never starts a node.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

HELP_FLAGS = ("-h", "--help")


@dataclass(frozen=True)
class ParameterSpec:
    """One node parameter: name, default, description, numeric range (low, high[, step]).

    A float default takes a floating-point range (low, high); an integer one (low, high, step).
    """

    name: str
    default: bool | int | float | str | tuple
    description: str
    value_range: tuple[float, ...] | None = None
    read_only: bool = False


def declare_parameters(node, specs: Iterable[ParameterSpec]) -> dict[str, object]:
    """Declare every spec on ``node`` (ranges checked by rclpy); return the values it got."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    values = {}
    for spec in specs:
        descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only)
        if spec.value_range is not None and isinstance(spec.default, float):
            low, high = spec.value_range[:2]
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=low, to_value=high, step=0.0)
            ]
        elif spec.value_range is not None:
            low, high, step = (int(v) for v in spec.value_range)
            descriptor.integer_range = [IntegerRange(from_value=low, to_value=high, step=step)]
        values[spec.name] = node.declare_parameter(spec.name, spec.default, descriptor).value
    return values


def format_default(value: object) -> str:
    """A default as it is written after ``-p name:=``: true/false, lists in brackets, '' empty."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_default(v) for v in value) + "]"
    if value == "":
        return "''"
    return str(value)


def format_range(spec: ParameterSpec) -> str:
    """``low..high`` of a numeric range, empty without one."""
    if spec.value_range is None:
        return ""
    return f"{spec.value_range[0]:.10g}..{spec.value_range[1]:.10g}"


def parameters_text(specs: Sequence[ParameterSpec]) -> str:
    """The parameter list of a node's help: name, default, range, description, one a line."""
    width = max(len(spec.name) for spec in specs)
    lines = ["ROS parameters (--ros-args -p NAME:=VALUE; default, [range], description):"]
    for spec in specs:
        bounds = f" [{format_range(spec)}]" if spec.value_range is not None else ""
        fixed = " (read at start)" if spec.read_only else ""
        lines.append(
            f"  {spec.name:<{width}}  {format_default(spec.default)}{bounds}  "
            f"{spec.description}{fixed}"
        )
    return "\n".join(lines)


def unit_of(description: str) -> tuple[str, str]:
    """(text, unit) of a description ending in ``[unit]``; ('-' for a name, a flag or a count)."""
    match = re.fullmatch(r"(.*?)\s*\[([^\]]+)\]", description)
    return (match.group(1), match.group(2)) if match else (description, "-")


def parameters_markdown(specs: Sequence[ParameterSpec]) -> str:
    """A Markdown table of the parameters: name, default, range, unit, meaning."""
    lines = ["| parameter | default | range | unit | meaning |", "| --- | --- | --- | --- | --- |"]
    for spec in specs:
        text, unit = unit_of(spec.description)
        fixed = " (read at start)" if spec.read_only else ""
        bounds = format_range(spec) or "-"
        default = format_default(spec.default)
        lines.append(f"| `{spec.name}` | `{default}` | {bounds} | {unit} | {text}{fixed} |")
    return "\n".join(lines)


def help_parser(prog: str, description: str, specs: Sequence[ParameterSpec]):
    """The argparse parser of a node's command line: -h/--help and the ROS arguments."""
    return argparse.ArgumentParser(
        prog=prog,
        usage=f"{prog} [-h] [--ros-args [-p NAME:=VALUE ...] [--params-file FILE] ...]",
        description=description,
        epilog=parameters_text(specs),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def exit_if_help(
    argv: Sequence[str] | None, prog: str, description: str, specs: Sequence[ParameterSpec]
) -> None:
    """Print the node's help and exit 0 when ``argv`` (default ``sys.argv``) asks for it before
    any ``--ros-args``; otherwise return and leave the arguments to rclpy."""
    args = list(sys.argv if argv is None else argv)[1:]
    if "--ros-args" in args:
        args = args[: args.index("--ros-args")]
    if any(flag in args for flag in HELP_FLAGS):
        help_parser(prog, description, specs).print_help()
        raise SystemExit(0)
