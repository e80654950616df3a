"""The robots a routing scene can hold (names only, so that records and CLIs need not import MuJoCo)."""

UR10 = "ur10"
"""The UR10-like arm driven through its joint actuators (:mod:`nailkit.sim.arm`)."""
FLOATING = "floating"
"""The hand on a free flange pulled by a mocap weld, without the arm (:mod:`nailkit.routing_world.floating`)."""
ROBOTS = (UR10, FLOATING)
