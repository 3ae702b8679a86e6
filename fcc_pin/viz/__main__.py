"""``python -m fcc_pin.viz [ROBOT]``: show a robot and keep the server up until Ctrl-C."""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from collections.abc import Sequence

from fcc_pin.viz.scene import show


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m fcc_pin.viz",
        description="Show a robot in a private meshcat viewer on 127.0.0.1, print its "
        'URL and server pid as JSON ({"url": ..., "pid": ...}), and keep the server up '
        "until Ctrl-C.",
    )
    parser.add_argument(
        "robot",
        nargs="?",
        default="paper-2dof",
        help='"paper-2dof" (default) or an example-robot-data name such as "ur5"',
    )
    return parser


def _main(argv: Sequence[str] | None = None) -> int:  # pragma: no cover - manual use
    """Show the robot named on the command line until Ctrl-C or the server dies.

    Args:
        argv: The arguments after the program name; ``None`` reads ``sys.argv``.

    Returns:
        The exit code, 0.
    """
    from fcc_pin.model.robot import load_robot

    args = _parser().parse_args(argv)
    viewer = show(load_robot(args.robot))
    print(json.dumps({"url": viewer.url, "pid": viewer.pid}), flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        while viewer.is_live:
            time.sleep(0.5)
    viewer.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
