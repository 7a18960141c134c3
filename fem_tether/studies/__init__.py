"""Validation studies: the computations behind the report, callable from Python.

Each module has one ``run(...)`` returning a frozen result (arrays, tables as data and
the study's ``checks``, a tuple of :class:`fem_tether.checks.Check`); none plots, none
writes a file. ``fem_tether.plots`` draws the results, ``fem_tether.report.sections``
renders them.

=============================  ===========================================================
module                         study
=============================  ===========================================================
``studies.verification``       FEM vs exact frequencies over meshes and element orders,
                               measured convergence orders (taut string, rotating free tip)
``studies.perturbation``       Section II of the paper: Fig. 1, Figs. 2-4, Table 1 three
                               ways (paper, perturbation theory, FEM) and the accuracy map
                               (Fig. 1 and the map read from the sweeps
                               ``cases/sweeps/perturbation-*.toml``)
``studies.flow``               Section III: steady-flow eigenvalues of the Galerkin model,
                               its order in the number of modes, eq. (30) against speed,
                               the Floquet exponent's convergence in N, the stability
                               chart of ``cases/sweeps/stability-chart-fig6.toml``
``studies.exudyn``             Exudyn's ANCF eigenvalue convergence and the end-mass series
=============================  ===========================================================

Example::

    from fem_tether.studies import verification
    study = verification.run()
    [(c.name, c.value, c.passed) for c in study.checks]

Import a study module by name (``from fem_tether.studies import flow``); importing the
package loads none of them (``studies.exudyn`` needs Exudyn when run).
"""
