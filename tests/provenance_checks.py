"""A check shared by the tests of every output that records what produced it (:mod:`nailkit.provenance`)."""

from __future__ import annotations

import platform
import subprocess
from importlib.metadata import version

from nailkit import __version__
from nailkit.provenance import SOURCE_ROOT

NAMED = ("mujoco", "numpy", "cadquery", "manifold3d", "trimesh")
"""The libraries every provenance must name (issue 20)."""


def assert_names_versions(values: dict) -> None:
    """``values`` names nailkit's version, this checkout's commit, Python's version and the installed libraries'."""
    assert values["nailkit"] == __version__
    assert values["python"] == platform.python_version()
    for name in NAMED:
        assert values["packages"][name] == version(name), name
    head = subprocess.run(["git", "-C", str(SOURCE_ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:  # the tests run from a checkout: its commit is named
        assert values["git"]["commit"] == head.stdout.strip() and isinstance(values["git"]["dirty"], bool)
    else:
        assert values["git"] is None
