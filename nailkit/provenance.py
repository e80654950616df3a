"""What produced an output: nailkit's version, its git commit (from a source checkout), Python's and the libraries'.

:func:`provenance` is recorded by every output that carries a measured or generated result
(a routing trial record, a benchmark's ``bench.json`` and report page, a design's manifest),
so that a figure can be traced to the code and the library versions it came from.
:func:`code_revision` tells two revisions of the code apart (a benchmark's trial digest).
Versions are read with :mod:`importlib.metadata` (no library is imported); git is asked only
when nailkit runs from a git checkout, and its absence or failure gives None, never an error.
"""

from __future__ import annotations

import functools
import hashlib
import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from nailkit import __version__

PACKAGES = ("mujoco", "numpy", "cadquery", "cadquery-ocp", "manifold3d", "trimesh")
"""Distributions whose versions shape nailkit's results (simulation, geometry, numerics)."""
GIT_TIMEOUT_S = 10.0
"""Longest wait for one git call, s (a hung git gives None, not a hung run)."""
SOURCE_ROOT = Path(__file__).resolve().parent.parent
"""The folder holding the ``nailkit`` package: a git checkout's root when run from source."""


def package_version(name: str) -> str | None:
    """The installed version of distribution ``name``, None if it is not installed."""
    try:
        return version(name)
    except PackageNotFoundError:
        return None


def _git(*args: str) -> str | None:
    """Output of ``git -C SOURCE_ROOT ARGS``, None if git is missing, fails or hangs."""
    try:
        done = subprocess.run(["git", "-C", str(SOURCE_ROOT), *args], capture_output=True, timeout=GIT_TIMEOUT_S,
                              stdin=subprocess.DEVNULL, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.decode("utf-8", "replace") if done.returncode == 0 else None


def git_state() -> dict | None:
    """``{"commit": sha, "dirty": bool}`` of the checkout nailkit runs from, or None outside one.

    Dirty: a tracked file differs from the commit (untracked files are not looked at). Only a
    checkout whose root holds this ``nailkit`` package counts (an installed copy inside some
    other repository is not one).
    """
    if not (SOURCE_ROOT / ".git").exists():
        return None
    top, commit = _git("rev-parse", "--show-toplevel"), _git("rev-parse", "HEAD")
    if top is None or commit is None or Path(top.strip()).resolve() != SOURCE_ROOT:
        return None
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit.strip(), "dirty": None if status is None else bool(status.strip())}


def code_revision() -> dict:
    """What tells this code apart from another revision: the git state plus, when dirty, the sha256 of
    ``git diff HEAD`` (so two different edits are two revisions); outside a checkout nailkit's version."""
    state = git_state()
    if state is None:
        return {"nailkit": __version__}
    if state["dirty"] is not False:
        diff = _git("diff", "HEAD", "--binary")
        state["diff_sha256"] = None if diff is None else hashlib.sha256(diff.encode()).hexdigest()
    return state


def provenance() -> dict:
    """What produces an output now, JSON-ready: ``nailkit`` (version), ``git`` (:func:`git_state`, None
    outside a checkout), ``python`` (version) and ``packages`` (name -> version, None if not installed)."""
    return {"nailkit": __version__, "git": git_state(), "python": platform.python_version(),
            "packages": {name: package_version(name) for name in PACKAGES}}


@functools.cache
def process_provenance() -> dict:
    """:func:`provenance` taken once per process, the first time it is asked for (a benchmark's worker asks as it
    starts, a trial as it begins): the code a process runs is the code it loaded then, so a checkout that moves on
    during a long run (a commit, an edit) does not change what the process's records say produced them."""
    return provenance()


def describe(values: dict) -> str:
    """One line of a :func:`provenance` dict, e.g.
    ``nailkit 0.1.0 (git 26cf71f8cc7c, dirty), Python 3.11.7, mujoco 4.1.0, ...``."""
    git = values.get("git")
    where = "" if not git else f" (git {str(git.get('commit'))[:12]}{', dirty' if git.get('dirty') else ''})"
    packages = ", ".join(f"{k} {v or 'not installed'}" for k, v in (values.get("packages") or {}).items())
    return f"nailkit {values.get('nailkit')}{where}, Python {values.get('python')}, {packages}"
