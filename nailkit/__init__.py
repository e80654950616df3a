"""nailkit: design, analyse and validate bio-inspired gripper fingernails for cable manipulation.

The names a script needs are importable from here (:data:`__all__`)::

    from nailkit import TrialConfig, run_trial
    record = run_trial(TrialConfig(seed=1))

They resolve lazily (module ``__getattr__``), and heavy libraries (cadquery, mujoco, matplotlib) are imported
inside the modules that need them, so importing ``nailkit`` and running ``nailkit --help`` stays fast.
"""

__version__ = "0.1.0"

_PUBLIC = {
    "run_trial": ("nailkit.routing.trial", "run_trial"),
    "TrialConfig": ("nailkit.routing.trial", "TrialConfig"),
    "RoutingSettings": ("nailkit.routing.settings", "RoutingSettings"),
    "load_design": ("nailkit.geometry.design", "load_design"),
    "plan": ("nailkit.planning.single_grasp", "plan_single_grasp"),
    "perceive": ("nailkit.perception.pipeline", "perceive"),
}
"""Public name -> (module, attribute) it stands for."""

__all__ = ["__version__", *_PUBLIC]


def __getattr__(name: str):
    """Import a public name's module on first use (:data:`_PUBLIC`)."""
    if name not in _PUBLIC:
        raise AttributeError(f"module 'nailkit' has no attribute {name!r}")
    import importlib

    module, attribute = _PUBLIC[name]
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_PUBLIC})
