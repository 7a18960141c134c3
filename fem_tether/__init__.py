"""fem-tether: cable FEM, perturbation theory, Galerkin flow model and Exudyn cross-checks for tethers."""
