"""Welded and massless bodies in huauv.fluid: a body with no joint of its own is folded into
its nearest moving ancestor (its geoms count for that body's buoyancy, drag and added mass
at their true poses), checked against the same model with MuJoCo's own ``fusestatic``,
which merges those bodies into their parents (geoms and inertia) before the plugin sees
them."""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pytest

from huauv_mj.core.errors import ParameterError
from huauv_mj.physics import hydro

TREE = """
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <body name="frame" pos="0.1 -0.2 0.05" euler="10 -20 5">
      <freejoint/>
      <geom name="core" type="box" size="0.2 0.12 0.05" density="400"/>
      <body name="arm" pos="0.25 0.05 0.02" euler="0 30 15">
        <geom name="arm" type="capsule" size="0.03 0.12" euler="0 90 0" density="{arm}"/>
        <body name="prop" pos="0.12 0 0.06" euler="5 0 40">
          <geom name="prop" type="cylinder" size="0.08 0.01" density="{prop}"/>
          <site name="rotor" size="0.08"/>
        </body>
      </body>
      <body name="float" pos="-0.2 0 -0.08">
        <geom name="float" type="ellipsoid" size="0.08 0.05 0.04" density="300"/>
      </body>
    </body>
    <body name="post" pos="2 0 0"><geom name="post" type="box" size="0.1 0.1 0.5"/></body>
  </worldbody>
  <actuator><motor name="rotor" site="rotor" gear="0 0 1 0 0 0"/></actuator>
</mujoco>
"""

WATER = {
    "geoms": "all",
    "waves": "0.05 2.5 0.3 0.1",
    "current": "0.2 -0.1 0",
    "rotors": "rotor",
    "rotor_water": "0.3",
    "rotor_effects": "all",
}


def _model(fuse: bool, arm: float = 700.0, prop: float = 0.0) -> mujoco.MjModel:
    """The tree in the water, or with ``fuse`` the same tree compiled by MuJoCo with
    ``fusestatic`` (its welded bodies merged into ``frame``, geoms and inertia)."""
    spec = mujoco.MjSpec.from_string(TREE.format(arm=arm, prop=prop))
    spec.compiler.fusestatic = fuse
    hydro.attach(spec, "frame", subtree=not fuse, **WATER)
    return spec.compile()


def _run(model: mujoco.MjModel, steps: int = 600) -> np.ndarray:
    data = mujoco.MjData(model)
    data.ctrl[:] = 3.0
    out = []
    for _ in range(steps):
        mujoco.mj_step(model, data)
        out.append(np.concatenate([data.qpos[:7], data.qvel[:6]]))
    return np.array(out)


@pytest.mark.parametrize("prop", [0.0, 900.0], ids=["massless prop", "prop with mass"])
def test_welded_bodies_are_their_moving_ancestor_as_mujoco_fuses_them(prop):
    """Crossing a wavy surface in a current with its rotor on: the tree with its welded
    arm, prop (massless or not) and float, and the same model fused by MuJoCo (one body,
    four geoms, the composite inertia), agree to round-off over 1.2 s."""
    welded, fused = _model(False, prop=prop), _model(True, prop=prop)
    assert welded.nbody == 6 and fused.nbody == 2  # world (+ post), frame (+ arm, prop, float)
    a, b = _run(welded), _run(fused)
    assert np.ptp(a[:, 2]) > 0.05  # it moves through the surface
    np.testing.assert_allclose(a, b, atol=1e-9, rtol=0)


def test_a_welded_body_reads_its_moving_ancestors_outputs():
    model = _model(False)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data)
    read = hydro.Readout(model)
    assert read.bodies() == [model.body("frame").id]
    assert read.body(data, "prop") == read.body(data, "frame")
    coef = hydro.coefficients(model, data, "arm")
    assert coef == hydro.coefficients(model, data, "frame")
    fused = _model(True)
    fdata = mujoco.MjData(fused)
    mujoco.mj_step(fused, fdata)
    whole = hydro.coefficients(fused, fdata, "frame")
    assert coef["volume"] == pytest.approx(whole["volume"], rel=1e-12)
    np.testing.assert_allclose(coef["added_mass"], whole["added_mass"], rtol=1e-9)


def test_a_body_welded_to_the_world_is_left_out_with_one_line():
    spec = mujoco.MjSpec.from_string(TREE.format(arm=700.0, prop=0.0))
    world_child = spec.worldbody.add_body(name="rig")
    world_child.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.1])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hydro.attach(spec, "world", subtree=True, geoms="all")
    texts = [str(w.message) for w in caught]
    assert len(texts) == 2, texts  # one line per body, none for the world itself
    assert any("body 'post' is welded to the world" in t and "left out" in t for t in texts)
    assert any("body 'rig' is welded to the world" in t for t in texts)
    model = spec.compile()
    assert hydro.Readout(model).bodies() == [model.body("frame").id]


def test_a_body_that_cannot_move_is_refused_naming_it():
    spec = mujoco.MjSpec.from_string(TREE.format(arm=700.0, prop=0.0))
    with pytest.raises(ParameterError, match="body 'post' is welded to the world.*add_freejoint"):
        hydro.attach(spec, "post")
    xml = """<mujoco><extension><plugin plugin="huauv.fluid"><instance name="w"/></plugin>
      </extension><worldbody><body name="b"><plugin instance="w"/>
      <geom type="box" size="0.1 0.1 0.1"/></body></worldbody></mujoco>"""
    hydro.load_plugin()
    with pytest.raises(ValueError, match="welded to the world.*cannot move"):
        mujoco.MjModel.from_xml_string(xml)


def test_freeing_the_model_before_its_data_is_safe():
    """dm_control's ``Physics.free()`` frees the model before the data, whose plugin instance
    is destroyed last: the instance keeps what it needs (MALLOC_PERTURB_ fills freed memory
    with 0x25 bytes, so a read of the freed model fails here rather than now and then)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = (
        "from huauv_mj import suite\n"
        "env = suite.load('cross_media', task_kwargs={'random': 0})\n"
        "env.reset()\n"
        "env.physics.free()\n"
    )
    root = Path(__file__).resolve().parent.parent
    env = dict(os.environ, PYTHONPATH=str(root), MALLOC_PERTURB_="37", MUJOCO_GL="osmesa")
    for _ in range(3):
        run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, timeout=300)  # fmt: skip
        assert run.returncode == 0, run.stderr


def test_one_rigid_body_takes_one_instance_and_a_mocap_body_is_no_welded_one():
    spec = mujoco.MjSpec.from_string(TREE.format(arm=700.0, prop=0.0))
    hydro.attach(spec, "frame", geoms="all")
    hydro.attach(spec, "prop", geoms="all", name="second")
    with pytest.raises(ValueError, match="'frame' and 'prop' are welded into one rigid body"):
        spec.compile()
    spec = mujoco.MjSpec.from_string(TREE.format(arm=700.0, prop=0.0))
    target = spec.worldbody.add_body(name="target", mocap=True, pos=[0, 0, -1])
    target.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.1], contype=0, conaffinity=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "welded to the world" line for it
        hydro.attach(spec, "target", geoms="all")
    model = spec.compile()
    assert hydro.Readout(model).bodies() == [model.body("target").id]
