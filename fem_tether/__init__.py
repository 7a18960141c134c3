"""fem-tether: cable FEM, perturbation theory, Galerkin flow model and Exudyn cross-checks for tethers."""

__version__ = "0.1.0"
