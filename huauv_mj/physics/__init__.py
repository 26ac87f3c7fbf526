"""Physics: the fluid MuJoCo lacks, and the vehicle's MuJoCo model.

- :mod:`~huauv_mj.physics.native`: the ``huauv.fluid`` engine plugin and the control-rate
  divider, in C (sources and their README beside them), built on first use;
- :mod:`~huauv_mj.physics.hydro`: the plugin's Python side: attach it to any model, read its
  state; with :mod:`~huauv_mj.physics.plugin_lib` (the library and its records),
  :mod:`~huauv_mj.physics.readout` (the outputs by name), :mod:`~huauv_mj.physics.weld`
  (welded bodies and the plugin's rows), :mod:`~huauv_mj.physics.geom_selection` (which
  geoms it immerses), :mod:`~huauv_mj.physics.mesh_hull` (convex hulls of open meshes) and
  :mod:`~huauv_mj.physics.fluid_body` (a vehicle's fluid geoms);
- :mod:`~huauv_mj.physics.model`: load a vehicle's model with its parameters and fluid;
- :mod:`~huauv_mj.physics.dispatch`: per-model dispatch of MuJoCo's process-global callbacks;
- :mod:`~huauv_mj.physics.python_fluid`: the paper's fluid in Python (``mjcb_passive``), a
  second implementation of the plugin's blend mode;
- :mod:`~huauv_mj.physics.ode`: the paper's equations of motion as a plain ODE.
"""
