"""``wheelclimb-rig``: one run of a running rig_node from the shell (StartRun, StopRun)."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from wheelclimb_sim import subcommands


def main(argv: Sequence[str] | None = None) -> int:
    return subcommands.run(sys.modules[__name__], "wheelclimb-rig", __doc__.splitlines()[0], argv)
