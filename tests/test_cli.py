"""The nailkit dispatcher: help, unknown commands, lazy heavy imports."""

from __future__ import annotations

import subprocess
import sys

from nailkit.cli import COMMANDS, main


def test_help_lists_every_command(capsys):
    try:
        main(["--help"])
    except SystemExit as exit_:
        assert exit_.code == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


def test_unknown_command_is_one_line_exit_2():
    result = subprocess.run([sys.executable, "-m", "nailkit", "frobnicate"], capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "frobnicate" in result.stderr
    assert "Traceback" not in result.stderr


def test_help_and_every_command_module_import_no_heavy_library():
    code = (
        "import sys, contextlib, importlib, io\n"
        "from nailkit.cli import COMMANDS, main\n"
        "for name in COMMANDS: importlib.import_module('nailkit.commands.' + name.replace('-', '_'))\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try: main(['--help'])\n"
        "    except SystemExit: pass\n"
        "heavy = ('cadquery', 'OCP', 'mujoco', 'matplotlib', 'trimesh', 'scipy', 'manifold3d')\n"
        "print(','.join(m for m in heavy if m in sys.modules))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    assert result.stdout.strip() == "", result.stdout + result.stderr


def test_every_command_module_has_the_interface():
    import argparse
    import importlib

    for name in COMMANDS:
        module = importlib.import_module("nailkit.commands." + name.replace("-", "_"))
        parser = argparse.ArgumentParser()
        module.add_arguments(parser)
        assert callable(module.run)
