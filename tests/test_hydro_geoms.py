"""Drag and added mass geom by geom (geometric immersion): each geom's own shape, immersion
and flow, summed onto the body with their moments; the added-mass matrix as the sum of the
geoms' Lamb matrices moved to the CoM with their coupling terms; the fluid independent of
the body's inertia axes; explicit per-body attributes as the override."""

import math

import mujoco
import numpy as np
import pytest
from native_counts import afresh

from huauv_mj.physics import hydro

RHO = 1000.0


def _compile(body: str, dt: float = 0.001, **config) -> mujoco.MjModel:
    xml = f"""<mujoco><option timestep="{dt}" density="0"/><worldbody>{body}</worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "b", **{"rho_air": 0.0, **config})
    return spec.compile()


def _free(geoms: str, z: float, mass: float, inertia: float) -> str:
    """Body b, free, at height z, its CoM at its origin with an explicit mass and inertia."""
    return (
        f'<body name="b" pos="0 0 {z}"><freejoint/>'
        f'<inertial pos="0 0 0" mass="{mass}" diaginertia="{inertia} {inertia} {inertia}"/>'
        f"{geoms}</body>"
    )


def _wrench(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The fluid's force (world) and torque about the CoM (world) on free body b."""
    mujoco.mj_forward(model, data)
    b = model.body("b").id
    rot = data.xmat[b].reshape(3, 3)
    force = data.qfrc_passive[:3].copy()
    torque_origin = rot @ data.qfrc_passive[3:6]  # about the body origin, world
    arm = data.xipos[b] - data.xpos[b]
    return np.concatenate([force, torque_origin - np.cross(arm, force)])


# a body symmetric about the planes x = 0 and y = 0, its parts at several heights (as a
# multirotor's rotors at two heights), lighter than water; CoM on the symmetry line
SYMMETRIC = """
  <geom type="box" size="0.10 0.06 0.03" pos="0 0 0" mass="0.6"/>
  <geom type="box" size="0.04 0.03 0.01" pos="0.16 0 0.05" mass="0.05"/>
  <geom type="box" size="0.04 0.03 0.01" pos="-0.16 0 0.05" mass="0.05"/>
  <geom type="ellipsoid" size="0.03 0.05 0.015" pos="0 0.13 -0.03" mass="0.05"/>
  <geom type="ellipsoid" size="0.03 0.05 0.015" pos="0 -0.13 -0.03" mass="0.05"/>
  <geom type="cylinder" size="0.02 0.04" pos="0.08 0.05 0" mass="0.02"/>
  <geom type="cylinder" size="0.02 0.04" pos="-0.08 0.05 0" mass="0.02"/>
  <geom type="cylinder" size="0.02 0.04" pos="0.08 -0.05 0" mass="0.02"/>
  <geom type="cylinder" size="0.02 0.04" pos="-0.08 -0.05 0" mass="0.02"/>
"""
PRINCIPAL = (0.004, 0.006, 0.009)  # moments of inertia [kg m^2]


def _rotation(euler_deg) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.radians(euler_deg), "xyz")
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, quat)
    return mat.reshape(3, 3)


def _symmetric_xml(tilt_deg) -> str:
    full = _rotation(tilt_deg) @ np.diag(PRINCIPAL) @ _rotation(tilt_deg).T
    six = (full[0, 0], full[1, 1], full[2, 2], full[0, 1], full[0, 2], full[1, 2])
    inertia = " ".join(f"{x:.17g}" for x in six)
    return f"""<body name="b" pos="0 0 -3"><freejoint/>
      <inertial pos="0 0 0.004" mass="0.9" fullinertia="{inertia}"/>{SYMMETRIC}</body>"""


def _symmetric_body(tilt_deg) -> mujoco.MjModel:
    return _compile(_symmetric_xml(tilt_deg))


def _rise(model: mujoco.MjModel, seconds: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    data = mujoco.MjData(model)
    b = model.body("b").id
    mujoco.mj_forward(model, data)
    path, quats = [], []
    for _ in range(round(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)
        path.append(data.xipos[b].copy())
        quats.append(data.xquat[b].copy())
    return np.array(path), np.array(quats)


def test_the_fluid_follows_the_geoms_not_the_inertia_axes():
    """A body symmetric about two vertical planes, its CoM on their line and its principal
    axes tilted by an explicit fullinertia, rises from rest under water straight up without
    turning, on the same path as the body with its inertia axes aligned (up to rounding)."""
    tilted, aligned = _symmetric_body((20.0, -12.0, 35.0)), _symmetric_body((0.0, 0.0, 0.0))
    assert not np.allclose(tilted.body_iquat[1], [1, 0, 0, 0])  # the axes are tilted
    path, quats = _rise(tilted)
    ref, _ = _rise(aligned)
    assert path[-1, 2] - path[0, 2] > 0.5  # it rose
    sideways = np.hypot(path[:, 0] - path[0, 0], path[:, 1] - path[0, 1]).max()
    assert sideways < 1e-3, sideways
    turned = 2.0 * np.degrees(np.arccos(np.clip(np.abs(quats[:, 0]), 0.0, 1.0))).max()
    assert turned < 0.1, turned
    assert np.abs(path - ref).max() < 1e-9, np.abs(path - ref).max()


def test_with_per_axis_coefficients_the_tilted_axes_push_it_sideways():
    """The override: explicit per-axis drag and added mass act along the inertia axes, so
    the same tilted body drifts (the reason the default is geom by geom)."""
    body = _symmetric_xml((20.0, -12.0, 35.0))
    model = _compile(body, drag_water=(0.05, 0.02, 0.08), added_mass=(0.5, 1.0, 3.0))
    data = mujoco.MjData(model)
    coef = hydro.coefficients(model, data, "b")
    assert not coef["geom_drag"] and not coef["geom_added_mass"]
    path, _ = _rise(model)
    assert np.hypot(path[-1, 0] - path[0, 0], path[-1, 1] - path[0, 1]) > 1e-3


def _added_matrix(body: str) -> np.ndarray:
    """Body b's added-mass matrix at its pose, after a forward pass."""
    model = _compile(body)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return hydro.added_mass_matrix(model, data, "b")


def _lamb_sphere(r: float) -> float:
    return 0.5 * RHO * 4.0 / 3.0 * math.pi * r**3


def test_the_added_mass_matrix_is_the_sum_of_the_geoms_moved_to_the_com():
    """A sphere's added mass m_a = rho V / 2 and no added inertia; one at r = (L, 0, 0) from
    the CoM adds m_a L^2 about y and z and the couplings M[v_y, w_z] = m_a L,
    M[v_z, w_y] = -m_a L (its velocity is v + w x r)."""
    r, L = 0.05, 0.2
    sphere = f'<geom type="sphere" size="{r}" pos="{L} 0 0"/>'
    ma, m_a = _added_matrix(_free(sphere, -2.0, 2.0, 0.1)), _lamb_sphere(r)
    want = np.zeros((6, 6))
    want[:3, :3] = m_a * np.eye(3)
    want[1, 5] = want[5, 1] = m_a * L
    want[2, 4] = want[4, 2] = -m_a * L
    want[4, 4] = want[5, 5] = m_a * L**2
    np.testing.assert_allclose(ma, want, atol=1e-9 * m_a)
    # two of them, at +-L: the couplings cancel
    ma = _added_matrix(
        _free(sphere + f'<geom type="sphere" size="{r}" pos="{-L} 0 0"/>', -2.0, 2.0, 0.1)
    )
    want = np.diag([2 * m_a] * 3 + [0, 2 * m_a * L**2, 2 * m_a * L**2])
    np.testing.assert_allclose(ma, want, atol=1e-9 * m_a)


def test_each_geom_is_blended_by_its_own_immersion():
    """Two spheres, one under water and one in the air (rho_air 0): the matrix holds the wet
    one's added mass only, about its own centre's offset."""
    r, L = 0.05, 0.2
    spheres = f'<geom type="sphere" size="{r}" pos="0 0 {-L}"/>'
    spheres += f'<geom type="sphere" size="{r}" pos="0 0 {L}"/>'
    ma, m_a = _added_matrix(_free(spheres, 0.0, 2.0, 0.1)), _lamb_sphere(r)
    want = np.zeros((6, 6))
    want[:3, :3] = m_a * np.eye(3)
    want[3, 3] = want[4, 4] = m_a * L**2
    want[0, 4] = want[4, 0] = -m_a * L  # r = (0, 0, -L): its velocity is v + w x r
    want[1, 3] = want[3, 1] = m_a * L
    np.testing.assert_allclose(ma, want, atol=1e-9 * m_a)


def test_drag_is_summed_geom_by_geom_with_its_moments():
    """A dumbbell of two spheres at +-L spinning at w about z in still water: each sphere
    moves at w L and drags 1/2 rho C_d pi r^2 (w L)^2, so the torque is -2 L that (each
    sphere's own spin drag is its strip estimate, added); nothing pushes the CoM."""
    r, L, w = 0.04, 0.25, 3.0
    spheres = f'<geom type="sphere" size="{r}" pos="{L} 0 0"/>'
    spheres += f'<geom type="sphere" size="{r}" pos="{-L} 0 0"/>'
    body = _free(spheres, -2.0, 50.0, 50.0)
    model = _compile(body, dt=1e-7, terms="linear_drag")
    data = mujoco.MjData(model)
    data.qvel[5] = w
    wrench = _wrench(model, data)
    want = -2.0 * L * 0.5 * RHO * math.pi * r**2 * (w * L) ** 2
    np.testing.assert_allclose(wrench[:3], 0.0, atol=1e-9)
    np.testing.assert_allclose(wrench[5], want, rtol=1e-6)
    # with its own rotation's drag: 2 x the strip estimate C_d E (E^4 + E^4) on r's extents
    model = _compile(body, dt=1e-7, terms="linear_drag angular_drag")
    data = mujoco.MjData(model)
    data.qvel[5] = w
    spin = 2 * 0.5 * RHO * (r * 2 * r**4) * w * w
    np.testing.assert_allclose(_wrench(model, data)[5], want - spin, rtol=1e-6)


def _two_boxes(e: float, h: float) -> str:
    return "".join(f'<geom type="box" size="{e} {e} {e}" pos="0 0 {z}"/>' for z in (-h, h))


def test_a_geom_in_the_air_gets_air_drag_only():
    """Two boxes, one below the surface and one above, moving sideways at v: the water drags
    the wet one at its submerged centroid, the air (rho_a) the dry one at its centre; the
    moment about the CoM is theirs."""
    e, h, v, rho_a = 0.05, 0.3, 0.7, 1.2
    body = _free(_two_boxes(e, h), 0.0, 80.0, 80.0)
    model = _compile(body, dt=1e-7, terms="linear_drag", rho_air=rho_a)
    data = mujoco.MjData(model)
    data.qvel[0] = v
    wrench = _wrench(model, data)
    area = (2 * e) ** 2
    wet, dry = 0.5 * RHO * area * v * v, 0.5 * rho_a * area * v * v
    np.testing.assert_allclose(wrench[:3], [-(wet + dry), 0.0, 0.0], rtol=1e-6, atol=1e-9)
    # torque about y: r x F with r = (0, 0, -h) for the wet one, (0, 0, h) for the dry one
    np.testing.assert_allclose(wrench[4], h * wet - h * dry, rtol=1e-6)


def test_the_drag_of_a_part_follows_the_flow_at_its_own_centre():
    """The same two boxes, both under water, in a sheared current: each sees the current at
    its own depth, so the deeper one is dragged by u(z) there."""
    e, h, u0, shear = 0.05, 0.3, 0.5, 0.8
    body = _free(_two_boxes(e, h), -1.0, 80.0, 80.0)
    flow = {"current": (u0, 0, 0), "current_shear": (shear, 0, 0)}
    model = _compile(body, dt=1e-7, terms="linear_drag", **flow)
    data = mujoco.MjData(model)
    wrench = _wrench(model, data)
    area = (2 * e) ** 2
    flows = [u0 - shear * depth for depth in (1 + h, 1 - h)]  # u(z) = current + shear z
    drags = [0.5 * RHO * area * u * abs(u) for u in flows]
    np.testing.assert_allclose(wrench[0], sum(drags), rtol=1e-6)
    np.testing.assert_allclose(wrench[4], -h * drags[0] + h * drags[1], rtol=1e-6)


def test_in_a_wave_each_part_is_dragged_by_the_orbital_velocity_at_its_centre():
    """The same two boxes at rest under a deep-water Airy wave: each is dragged by
    -1/2 rho A |u| u, u the wave's orbital velocity at its own centre (written here in
    numpy). With the waves' inertia force on, which takes the water's motion at those
    centres too and shares it with the drag, the drag is the same."""
    e, h, a, period = 0.05, 0.3, 0.2, 2.0
    w = 2 * math.pi / period
    k = w * w / 9.81
    body = _free(_two_boxes(e, h), -1.0, 80.0, 80.0)
    wave = {"waves": (a, period, 0.0, 0.0)}

    def wrench(terms: str, inertia: float) -> np.ndarray:
        model = _compile(body, dt=1e-7, terms=terms, wave_inertia=inertia, **wave)
        data = mujoco.MjData(model)
        data.time = 0.3
        return _wrench(model, data)

    area, force = (2 * e) ** 2, np.zeros(3)
    for z in (-1 - h, -1 + h):
        psi, decay = -w * 0.3, math.exp(k * z)
        u = a * w * decay * np.array([math.cos(psi), 0.0, math.sin(psi)])
        force += 0.5 * RHO * area * np.linalg.norm(u) * u
    drag = wrench("linear_drag", 0.0)
    np.testing.assert_allclose(drag[:3], force, rtol=1e-6)
    shared = wrench("buoyancy linear_drag", 1.0) - wrench("buoyancy", 1.0)
    np.testing.assert_allclose(shared, drag, rtol=1e-12, atol=1e-12 * np.abs(drag).max())


@pytest.mark.parametrize("key", ["drag_water", "angular_drag_air"])
def test_an_explicit_drag_attribute_makes_the_drag_per_body(key):
    body = """<body name="b" pos="0 0 -1"><freejoint/><geom type="box" size=".1 .1 .1"/></body>"""
    model = _compile(body, **{key: (0.01, 0.02, 0.03)})
    coef = hydro.coefficients(model, mujoco.MjData(model), "b")
    assert not coef["geom_drag"] and coef["geom_added_mass"]
    model = _compile(body, added_inertia=(0.01, 0.02, 0.03))
    coef = hydro.coefficients(model, mujoco.MjData(model), "b")
    assert coef["geom_drag"] and not coef["geom_added_mass"]


def test_a_body_as_wet_as_a_step_ago_keeps_its_added_mass_and_its_factor():
    """The blended added-mass matrix and the lone solve's Cholesky factor are kept while
    every geom is as wet, and entering or leaving as fast, as the step before (a body wholly
    under water, or in air). A body rising from deep water, tumbling, through the surface to
    float there is at every state bit for bit what a fresh mjData (nothing kept) computes
    there, and so are its mj_copyData copies and the data reset; it blends afresh only while
    some geom's immersion changes, and factors afresh only then too."""
    model = _compile(_symmetric_xml((0.0, 0.0, 0.0)).replace('pos="0 0 -3"', 'pos="0 0 -0.8"'))
    data = mujoco.MjData(model)
    data.qvel[:6] = (0.2, -0.1, 1.6, 2.0, -1.5, 1.0)

    def as_fresh(warm: mujoco.MjData, why: object) -> None:
        fresh = mujoco.MjData(model)
        fresh.qpos[:], fresh.qvel[:], fresh.time = warm.qpos, warm.qvel, warm.time
        mujoco.mj_forward(model, fresh)
        mujoco.mj_forward(model, warm)  # the warm one: it keeps what its last step blended
        assert (warm.qfrc_passive == fresh.qfrc_passive).all(), why
        assert (warm.qacc == fresh.qacc).all(), why

    kept = changed = 0
    for step in range(1500):
        mujoco.mj_step(model, data)
        before = afresh(data)
        as_fresh(data, step)
        _, blended, factored = (a - b for a, b in zip(afresh(data), before, strict=True))
        assert factored <= blended  # a kept row keeps its system
        kept, changed = kept + (blended == 0), changed + (blended > 0)
        if step in (300, 1499):  # deep, and floating: a copy carries what it keeps
            copy = mujoco.MjData(model)
            mujoco.mj_copyData(copy, model, data)
            mujoco.mj_step(model, copy)
            as_fresh(copy, ("copy", step))
    fraction = hydro.Readout(model).body(data, "b").fraction
    assert kept > 400 and changed > 80 and 0.0 < fraction, (kept, changed, fraction)
    mujoco.mj_resetData(model, data)
    as_fresh(data, "reset")
