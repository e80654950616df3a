"""The analytic force-stroke model of the nail (paper Eqs. 1-8), in plain numpy.

* :mod:`~nailkit.model.contact`, :mod:`~nailkit.model.force`: the raw slack-mode closed forms;
* :mod:`~nailkit.model.grasp`: :func:`~nailkit.model.grasp.grasp_state`, modes, geometry, forces, d*;
* :mod:`~nailkit.model.tight`: the tight-mode squeeze estimate, one model per cable construction;
* :mod:`~nailkit.model.strength`: nail thickness along the arc, bending stress, safety factor;
* :mod:`~nailkit.model.sweep`: closed-form maps, the design margin and the recommendation;
* :mod:`~nailkit.model.study`, :mod:`~nailkit.model.figures`: the ``nailkit sweep`` outputs.
"""
