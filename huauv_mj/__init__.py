"""huauv-mj: a MuJoCo simulator for hybrid aerial-underwater vehicles.

Importing this package does not import MuJoCo (so :mod:`controllers` can use
:mod:`huauv_mj.core.params`); the simulator modules import it on demand.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
