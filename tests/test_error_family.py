"""Library paths that used to raise a bare ValueError / KeyError now raise the nailkit family, naming the problem."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from nailkit.errors import (DesignError, GeometryError, MissingExtraError, PerceptionError, SimulationError,
                            UnknownNameError)
from nailkit.geometry import cad
from nailkit.geometry.clearance import to_manifold
from nailkit.geometry.printability import check_mesh, orientation_of
from nailkit.perception.evaluate import score
from nailkit.perception.task_config import SlotEstimate, TaskConfig


@pytest.mark.parametrize("call", [lambda: cad.assembly_transform("C", 20.0, 30.0),
                                  lambda: cad.jaw_part(None, "left")])
def test_an_unknown_jaw_lists_the_jaws(call):
    with pytest.raises(UnknownNameError, match=r"unknown jaw .*; known: A, B"):
        call()


def test_tessellating_a_degenerate_face_is_a_geometry_error():
    import cadquery as cq

    collinear = cq.Wire.makePolygon([cq.Vector(0, 0, 0), cq.Vector(1, 0, 0), cq.Vector(2, 0, 0)], close=True)
    with pytest.raises(GeometryError, match="no triangulation"):
        cad.tessellate(cq.Face.makeFromWires(collinear), 0.1, 0.5)


@pytest.mark.parametrize(
    "linear, angular, name", [(0.0, 0.5, "linear_tolerance_mm"), (0.1, float("nan"), "angular_tolerance_deg")]
)
def test_tessellation_tolerances_must_be_positive(linear, angular, name):
    import cadquery as cq

    with pytest.raises(DesignError, match=name):  # OCCT would raise its own Standard_NumericError
        cad.tessellate(cq.Solid.makeBox(1, 1, 1), linear, angular)


def test_an_open_mesh_is_not_a_manifold():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2]])  # a tetrahedron without its slanted face
    with pytest.raises(GeometryError, match="not a closed 2-manifold"):
        to_manifold(vertices, faces)
    assert to_manifold(vertices, np.vstack([faces, [[1, 2, 3]]])).volume() == pytest.approx(1 / 6)


def test_an_unknown_printability_check_or_orientation_lists_the_known_ones():
    import trimesh

    box = trimesh.creation.box((10.0, 10.0, 10.0))
    report = check_mesh(box)
    assert report.check("watertight").passed
    with pytest.raises(UnknownNameError, match="unknown printability check 'wall'; known: .*min_wall"):
        report.check("wall")
    assert orientation_of(box, "-z").bed_area_mm2 == pytest.approx(100.0)
    with pytest.raises(UnknownNameError, match=r"unknown print orientation 'down'; known: \+x, \+y"):
        orientation_of(box, "down")


def test_scoring_a_different_slot_count_is_a_perception_error():
    slot = SlotEstimate((0.1, 0.0, 0.01), (1.0, 0.0, 0.0), 0.03, 0.02, 0.02, 0.01)
    nodes = tuple((0.01 * i, 0.0, 0.003) for i in range(5))
    config = TaskConfig.build((slot,), (0.0, 0.0, 0.003), nodes, 0.04, 0.006, (0.0, 0.0, 1.0), 0.0)
    truth = dict(slot_centres_m=[(0.1, 0.0, 0.01)] * 2, slot_axes=[(1.0, 0.0, 0.0)] * 2,
                 centreline_m=np.array(nodes), fixed_end_m=(0.0, 0.0, 0.003), cable_length_m=0.04)
    with pytest.raises(PerceptionError, match="1 slots estimated, 2 true") as error:
        score(config, **truth)
    assert error.value.stage == "score"
    truth.update(slot_centres_m=truth["slot_centres_m"][:1], slot_axes=truth["slot_axes"][:1])
    assert score(config, **truth).slot_centre_errors_m == (0.0,)


def test_an_unknown_flex_lists_the_flexes():
    from nailkit.cables import load_cable
    from nailkit.sim.cable import add_flex_cable, flex_vertices
    from nailkit.sim.scene import PhysicsSettings, new_spec

    import mujoco

    spec = new_spec(PhysicsSettings(integrator="discrete"))
    add_flex_cable(spec, load_cable("usb-6mm"), np.array([[0, 0.01 * i, 0.01] for i in range(3)]), name="rope")
    model = spec.compile()
    with pytest.raises(UnknownNameError, match="unknown flex 'cable_flex'; known: rope_flex"):
        flex_vertices(model, mujoco.MjData(model))
    assert flex_vertices(model, mujoco.MjData(model), "rope_flex").shape == (3, 3)



@pytest.mark.parametrize("error", [
    DesignError("slots", 9, "must be 1-4"),
    UnknownNameError("cable", "garden-hose", ["usb-4mm", "usb-6mm"]),
    PerceptionError("slots", "2 slots visible, 3 expected"),
    SimulationError("routing trial diverged", problems=["non-finite state"]),
    MissingExtraError("the Ray executor", "ray", "ray"),
])
def test_errors_cross_processes_with_their_message_and_fields(error):
    """A trial's error pickles back whole (a worker process returns it): no constructor re-run with the message."""
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error) and vars(back) == vars(error)
    assert getattr(back, "msg", None) == getattr(error, "msg", None)  # ImportError's message field
