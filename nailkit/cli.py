"""The ``nailkit`` command: a thin dispatcher over the API.

Each sub-command lives in ``nailkit/commands/<name>.py`` with ``add_arguments(parser)`` and
``run(args) -> int``; only the chosen one is imported, so ``nailkit --help`` stays fast.
Errors the user can cause (:class:`~nailkit.errors.NailkitError`, bad flags, unreadable
files) print one line on stderr and exit with code 2. SIGINT and SIGTERM stop a run with one
"interrupted" line that says what became of its outputs, exit code 130 / 143
(:mod:`nailkit.interrupts`); the handlers are installed before anything else is imported.
"""

from __future__ import annotations

import sys

from nailkit.interrupts import Interrupted, handle_signals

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
    "plan": "routing plan of a perceived task (single-grasp, or the pick-and-place baseline one slot at a time): "
    "JSON, URScript, plot",
    "route": "end-to-end routing trial in MuJoCo (UR10-like arm; single-grasp or pick-and-place), scored from truth",
    "bench": "routing benchmark over cables, seeds and strategies (resumable, parallel): tables, figures, HTML report",
}


MUJOCO_COMMANDS = frozenset(
    {"demo", "export-mjcf", "validate-force", "pickup", "perceive", "recommend", "route", "bench"}
)
"""Commands that simulate or render with MuJoCo."""


def _one_line_parser(**kwargs):
    """An argparse parser that reports a bad flag on one line (exit 2) instead of usage + message."""
    import argparse

    class OneLineParser(argparse.ArgumentParser):
        def error(self, message: str):  # noqa: D401 - argparse API
            self.exit(2, f"{self.prog}: error: {message}\n")

    return OneLineParser(**kwargs)


def _module_name(command: str) -> str:
    return "nailkit.commands." + command.replace("-", "_")


def _top_parser():
    import argparse

    from nailkit import __version__

    parser = _one_line_parser(
        prog="nailkit",
        description="Design, analyse and validate bio-inspired gripper fingernails for cable manipulation.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="commands:\n" + "\n".join(f"  {name:<15} {text}" for name, text in COMMANDS.items())
        + "\n\n'nailkit COMMAND --help' shows a command's options.",
    )
    parser.add_argument("--version", action="version", version=f"nailkit {__version__}")
    parser.add_argument("command", choices=list(COMMANDS), metavar="COMMAND", help="one of the commands below")
    return parser


def _start_mujoco() -> None:
    """Import mujoco now, so that a broken rendering setup (a bad MUJOCO_GL) is one clear error."""
    from nailkit.errors import SimulationError

    try:
        import mujoco  # noqa: F401
    except (ImportError, RuntimeError, OSError) as exc:
        raise SimulationError(
            f"MuJoCo cannot start ({exc}); MUJOCO_GL selects its renderer: egl, osmesa or glfw"
        ) from None


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``nailkit`` console script; returns the exit code."""
    with handle_signals() as signals:
        argv = sys.argv[1:] if argv is None else list(argv)
        command = f"nailkit {argv[0]}" if argv and not argv[0].startswith("-") else "nailkit"
        try:
            code = _run(argv)
            signals.closed = True  # done: a signal from now on changes nothing
            return code
        except Interrupted as exc:
            print(f"{command}: {exc.message()}", file=sys.stderr)
            return exc.exit_code
        except Exception as exc:
            if signals.raised is None and isinstance(exc, _nailkit_error()):
                print(f"{command}: error: {exc}", file=sys.stderr)
                return 2
            if signals.raised is None:
                raise
            # the interrupt surfaced as another error (e.g. inside a library's import)
            interrupted = Interrupted(signals.raised)
            print(f"{command}: {interrupted.message()}", file=sys.stderr)
            return interrupted.exit_code


def _nailkit_error() -> type:
    from nailkit.errors import NailkitError

    return NailkitError


def _run(argv: list[str]) -> int:
    import importlib
    import os

    top = _top_parser()
    if not argv or argv[0].startswith("-"):
        top.parse_args(argv or ["--help"])
        return 0
    command = top.parse_args(argv[:1]).command
    # Offscreen rendering needs a GL backend chosen before mujoco is first imported; EGL works
    # headless on CPU (Mesa). A user's own MUJOCO_GL is kept.
    os.environ.setdefault("MUJOCO_GL", "egl")
    if command in MUJOCO_COMMANDS:
        _start_mujoco()
    module = importlib.import_module(_module_name(command))
    parser = _one_line_parser(prog=f"nailkit {command}", description=COMMANDS[command])
    module.add_arguments(parser)
    args = parser.parse_args(argv[1:])
    return int(module.run(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
