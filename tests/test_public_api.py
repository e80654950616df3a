"""The public API: ``nailkit.__all__`` names resolve lazily to the objects they stand for."""

from __future__ import annotations

import subprocess
import sys

import pytest

import nailkit


def test_every_public_name_resolves_to_its_object():
    from nailkit.geometry.design import load_design
    from nailkit.perception.pipeline import perceive
    from nailkit.planning.single_grasp import plan_single_grasp
    from nailkit.routing.settings import RoutingSettings
    from nailkit.routing.trial import TrialConfig, run_trial

    expected = {"run_trial": run_trial, "TrialConfig": TrialConfig, "RoutingSettings": RoutingSettings,
                "load_design": load_design, "plan": plan_single_grasp, "perceive": perceive}
    assert set(nailkit.__all__) == {"__version__", *expected}
    for name, obj in expected.items():
        assert getattr(nailkit, name) is obj
    namespace: dict = {}
    exec("from nailkit import *", namespace)
    assert {name: namespace[name] for name in expected} == expected


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no_such_name"):
        nailkit.no_such_name  # noqa: B018


def test_importing_nailkit_imports_none_of_them():
    code = "import sys, nailkit; print(sorted(m for m in sys.modules if m.startswith('nailkit')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['nailkit']"
