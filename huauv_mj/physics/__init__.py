"""Physics: the fluid MuJoCo lacks, and the vehicle's MuJoCo model.

- :mod:`~huauv_mj.physics.native`: the ``huauv.fluid`` engine plugin and the control-rate
  divider, in C (sources and their README beside them), built on first use;
- :mod:`~huauv_mj.physics.hydro`: the plugin's Python side: attach it to any model, read its
  state;
- :mod:`~huauv_mj.physics.model`: load a vehicle's model with its parameters and fluid;
- :mod:`~huauv_mj.physics.dispatch`: per-model dispatch of MuJoCo's process-global callbacks;
- :mod:`~huauv_mj.physics.python_fluid`: the paper's fluid in Python (``mjcb_passive``), a
  second implementation of the plugin's blend mode;
- :mod:`~huauv_mj.physics.ode`: the paper's equations of motion as a plain ODE.
"""
