"""The routing layer: the one package that joins the simulator (:mod:`nailkit.sim`) and perception.

:mod:`nailkit.routing.observe` builds, observes, perceives and scores a seeded scene; the
end-to-end pipeline and its benchmark follow in later issues.
"""
