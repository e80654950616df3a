"""The routing planner: pure geometry over numpy (no MuJoCo), so a simulated and a real robot run one plan.

* :mod:`~nailkit.planning.inputs`: the task file (a ``perceive --json`` output) and its checks;
* :mod:`~nailkit.planning.preprocess`: collision circles and adjust steps;
* :mod:`~nailkit.planning.voting`: the multi-weight grasp-point vote;
* :mod:`~nailkit.planning.hand`: w_g, h_g, R_g and the open / slack / tight strokes from the model;
* :mod:`~nailkit.planning.primitives`: grasp, offset, guide, insert, adjust, place, release and their timed waypoints;
* :mod:`~nailkit.planning.plan`: the Plan, the PickAndPlacePlan and their JSON schema;
* :mod:`~nailkit.planning.single_grasp`: :func:`~nailkit.planning.single_grasp.plan_single_grasp`;
* :mod:`~nailkit.planning.pick_and_place`: the flat-pad baseline, one slot per plan,
  :func:`~nailkit.planning.pick_and_place.plan_pick_and_place`;
* :mod:`~nailkit.planning.urscript`, :mod:`~nailkit.planning.plot`: URScript export, top view.
"""
