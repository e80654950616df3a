"""The simulated routing world: the seeded layouts and the robots that route a cable through them.

Built from the MuJoCo building blocks of :mod:`nailkit.sim` (cable, slots, gripper, camera, stepping loop);
it knows nothing of perception, planning or the routing pipeline (``tests/test_boundaries.py``).

* :mod:`~nailkit.routing_world.scenario`: the seeded layout sampler (slots, cable, noise; ``sim/scenarios.toml``);
* :mod:`~nailkit.routing_world.world`: the settled routing world of a scenario and its truth;
* :mod:`~nailkit.routing_world.routing_scene`: the world with a robot, the nailed hand and the cameras;
* :mod:`~nailkit.routing_world.ik`: the arm's kinematics (mink) and its base placement at the workspace;
* :mod:`~nailkit.routing_world.tracker`: the ``Tracker`` protocol both robots implement;
* :mod:`~nailkit.routing_world.arm_control`: the arm tracker (differential IK to the joint actuators);
* :mod:`~nailkit.routing_world.floating`: the floating robot (the hand on a mocap weld) and its tracker;
* :mod:`~nailkit.routing_world.robots`: the robot names (no MuJoCo import);
* :mod:`~nailkit.routing_world.top_view`: the top-view still of a final state (no simulator).
"""
