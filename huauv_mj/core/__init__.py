"""The core: what every layer and the control laws share, with no MuJoCo.

- :mod:`~huauv_mj.core.errors`: ParameterError, the error of every bad value;
- :mod:`~huauv_mj.core.params`: the vehicle's parameters (frozen dataclasses) and eq. 5's density;
- :mod:`~huauv_mj.core.water`: the water: immersion mode, waves, current;
- :mod:`~huauv_mj.core.vehicles`: the vehicles there are, their models and parameters;
- :mod:`~huauv_mj.core.jit`: numba compilation of the laws, with a pure-Python fallback;
- :mod:`~huauv_mj.core.files`: atomic writes and the data files shipped with the package.

This layer, and only this one, is what :mod:`controllers` imports.
"""
