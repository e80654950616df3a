"""The ``nailkit`` command: a thin dispatcher over the API.

Each sub-command lives in ``nailkit/commands/<name>.py`` with ``add_arguments(parser)`` and
``run(args) -> int``; only the chosen one is imported, so ``nailkit --help`` stays fast.
Errors the user can cause (:class:`~nailkit.errors.NailkitError`, bad flags) print one line
on stderr and exit with code 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from nailkit import __version__
from nailkit.errors import NailkitError

COMMANDS: dict[str, str] = {
    "demo": "run the main job on the shipped default design",
    "design": "write printable nail parts (STL/STEP/3MF) and a manifest for a design",
    "check": "report printability of a mesh (STL/3MF)",
    "force": "contact force, angle and grasp mode at one stroke (analytic model)",
    "sweep": "sweep inner radius x cable diameter x stroke; CSV, figures, recommendation",
    "recommend": "the smallest nail with a robust slack window for a gripper and cable set; design, files, figure",
    "export-mjcf": "write the MuJoCo force-validation fixture of a design",
    "validate-force": "compare simulated contact forces with the model over the slack window",
    "pickup": "simulate picking a cable off the table with nails or flat pads",
    "perceive": "render a seeded routing scene and estimate slots and cable from RGB-D",
    "plan": "routing plan of a perceived task (single-grasp, or the pick-and-place baseline one slot at a time): JSON, URScript, plot",
    "route": "end-to-end single-grasp routing trial in MuJoCo (UR10-like arm), scored from truth",
}


class _OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad flag on one line (exit 2) instead of usage + message."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def _module_name(command: str) -> str:
    return "nailkit.commands." + command.replace("-", "_")


def _top_parser() -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog="nailkit",
        description="Design, analyse and validate bio-inspired gripper fingernails for cable manipulation.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="commands:\n" + "\n".join(f"  {name:<15} {text}" for name, text in COMMANDS.items())
        + "\n\n'nailkit COMMAND --help' shows a command's options.",
    )
    parser.add_argument("--version", action="version", version=f"nailkit {__version__}")
    parser.add_argument("command", choices=list(COMMANDS), metavar="COMMAND", help="one of the commands below")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``nailkit`` console script; returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    top = _top_parser()
    if not argv or argv[0].startswith("-"):
        top.parse_args(argv or ["--help"])
        return 0
    command = top.parse_args(argv[:1]).command
    # Offscreen rendering needs a GL backend chosen before mujoco is first imported; EGL works
    # headless on CPU (Mesa). A user's own MUJOCO_GL is kept.
    os.environ.setdefault("MUJOCO_GL", "egl")
    module = importlib.import_module(_module_name(command))
    parser = _OneLineParser(prog=f"nailkit {command}", description=COMMANDS[command])
    module.add_arguments(parser)
    args = parser.parse_args(argv[1:])
    try:
        return int(module.run(args) or 0)
    except NailkitError as exc:
        print(f"nailkit {command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"nailkit {command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
