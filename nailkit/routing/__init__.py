"""The routing layer: the one package that joins the routing world (:mod:`nailkit.routing_world`), perception and
planning.

:mod:`~nailkit.routing.observe` builds, observes, perceives and scores a seeded scene; :mod:`~nailkit.routing.trial`
runs one routing trial (observe, perceive, plan, execute through :mod:`~nailkit.routing.executor`, score from the
truth only with :mod:`~nailkit.routing.score`) into a :class:`~nailkit.routing.record.TrialRecord`;
:mod:`~nailkit.routing.bench` maps trials over a benchmark's tasks, and :mod:`~nailkit.routing.tables` and
:mod:`~nailkit.routing.report` write its tables and report. See docs/routing.md.
"""
