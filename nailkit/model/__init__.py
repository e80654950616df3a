"""The analytic force-stroke model of the nail (paper Eqs. 1-8), in plain numpy.

* :mod:`~nailkit.model.contact`, :mod:`~nailkit.model.force`: the raw slack-mode closed forms;
* :mod:`~nailkit.model.grasp`: :func:`~nailkit.model.grasp.grasp_state`, modes, geometry, forces, d*;
* :mod:`~nailkit.model.tight`: the tight-mode squeeze estimate, one model per cable construction;
* :mod:`~nailkit.model.strength`: nail thickness along the arc, bending stress, safety factor;
* :mod:`~nailkit.model.point`: the model at one stroke as ``nailkit force`` reports it;
* :mod:`~nailkit.model.sweep`: closed-form maps over (R_i, D_c, mu) and the strength map;
* :mod:`~nailkit.model.recommend`, :mod:`~nailkit.model.recommend_files`: the robust-window
  recommender and the files of ``nailkit recommend``;
* :mod:`~nailkit.model.study`, :mod:`~nailkit.model.figures`: the ``nailkit sweep`` outputs.
"""
