"""Pictures: offscreen renders, the scenery, the committed clips and the live viewer.

- :mod:`~huauv_mj.pictures.render`: a scenario to MP4 or PNG (OSMesa, EGL or GLFW);
- :mod:`~huauv_mj.pictures.scenery`: tracking camera, fog, waves and rotors for pictures;
- :mod:`~huauv_mj.pictures.clips`: the clips in ``renders/``;
- :mod:`~huauv_mj.pictures.viewer`: ``huauv view``, the scenario in MuJoCo's viewer.
"""
