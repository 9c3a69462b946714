"""rotoropt: aeroelastic analysis and optimization of helicopter rotor blades.

Units as in docs/input.md: nondimensional (length by the radius R, mass per length by m0, time by
1/Omega), angles in degrees, frequencies and Floquet roots per rev (by Omega), box-beam spar
dimensions in inches. Vectors are float64 numpy arrays of shape (n_variables,), n_variables =
len(Case.names). See docs/python.md.

The package: the compiled core rotoropt._core (Case, optimize, InputError, ConvergenceError, all
re-exported here) and rotoropt.study (design studies on a Dask cluster, docs/studies.md; sweeps so far).
"""
from rotoropt._core import Case, ConvergenceError, InputError, optimize

__all__ = ["Case", "ConvergenceError", "InputError", "optimize"]

# Named by the package, where they are imported from (repr, help, pickle), not by the core.
for _name in __all__:
    globals()[_name].__module__ = __name__
del _name
