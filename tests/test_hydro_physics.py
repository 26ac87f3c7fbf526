"""The huauv.fluid plugin's geometric immersion, drag, added mass, currents and waves against
closed forms, each with its tolerance."""

import math

import mujoco
import numpy as np
import pytest

from huauv_mj.physics import hydro

RHO, G = 1000.0, 9.81


def model_of(geom: str, density: float, pos=(0.0, 0.0, 0.0), timestep=0.001, **config):
    """One free body with ``geom`` (MJCF attributes) of ``density``, attached to the water."""
    hydro.load_plugin()
    xml = f"""<mujoco><option timestep="{timestep}"/><worldbody>
      <body name="b" pos="{pos[0]} {pos[1]} {pos[2]}"><freejoint/>
        <geom name="g" {geom} density="{density}"/></body></worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "b", **config)
    return spec.compile()


def heights(model, seconds, z0=None, qvel=None):
    data = mujoco.MjData(model)
    if z0 is not None:
        data.qpos[2] = z0
    if qvel is not None:
        data.qvel[:] = qvel
    steps = round(seconds / model.opt.timestep)
    out = np.empty((steps, 3))
    for k in range(steps):
        mujoco.mj_step(model, data)
        out[k] = data.qpos[:3]
    return out, data


def test_a_box_of_density_500_floats_at_half_its_height():
    """0.4 x 0.4 x 0.1 m, 500 kg/m^3: the static draft (where the plugin's forces balance the
    weight) is 5 cm less the air's buoyancy (0.06 mm), to 1e-5 m; dropped from 3 cm too high,
    it settles within 1 mm of it (quadratic drag is all that damps its heave: no radiation)."""
    model = model_of('type="box" size="0.2 0.2 0.05"', 500.0, pos=(0, 0, 0.03), timestep=0.002)
    data = mujoco.MjData(model)

    def lift(zc):
        data.qpos[:] = (0.0, 0.0, zc, 1.0, 0.0, 0.0, 0.0)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        return data.qacc[2]

    lo, hi = -0.05, 0.05
    for _ in range(60):
        lo, hi = ((lo + hi) / 2, hi) if lift((lo + hi) / 2) > 0 else (lo, (lo + hi) / 2)
    static = 0.05 - lo
    rho_air = 1.225
    exact = 0.1 * (500.0 - rho_air) / (RHO - rho_air)
    assert static == pytest.approx(exact, abs=1e-5)
    assert abs(static - 0.05) < 1e-3
    z, data = heights(model, 60.0, z0=0.03)
    settled = 0.05 - z[-2500:, 2].mean()  # the last 5 s
    assert abs(settled - 0.05) < 1e-3 and abs(settled - exact) < 2e-4
    out = hydro.Readout(model).body(data, "b")
    assert out.fraction == pytest.approx(exact / 0.1, abs=0.1)


def test_heave_period_matches_the_closed_form():
    """T = 2 pi sqrt((m + m_a) / (rho g A_wp)), within 5 %, with m_a the plugin's heave added
    mass at the waterline (the configured water value, blended by the half immersion)."""
    added = 4.0
    model = model_of(
        'type="box" size="0.2 0.2 0.05"',
        500.0,
        terms="buoyancy added_mass",
        added_mass=(0.0, 0.0, added),
        added_inertia=(0.0, 0.0, 0.0),
        rho_air=0.0,
    )
    mass = float(model.body_mass[1])
    z, _ = heights(model, 6.0, z0=0.05 - 0.05 + 0.002)  # 2 mm above equilibrium
    zc = z[:, 2] - z[:, 2].mean()
    ups = np.nonzero((zc[:-1] < 0) & (zc[1:] >= 0))[0]
    period = np.diff(ups).mean() * model.opt.timestep
    m_a = 0.5 * added  # half immersed, no air
    expected = 2 * math.pi * math.sqrt((mass + m_a) / (RHO * G * 0.4 * 0.4))
    assert period == pytest.approx(expected, rel=0.05)
    assert len(ups) > 8


@pytest.mark.parametrize("heel_deg", [2.0, 5.0])
def test_a_heeled_box_rights_itself_with_rho_g_v_gm_sin_phi(heel_deg):
    """Wall-sided box at its waterline, heeled about its CoM (on the waterline):
    M = rho g V GM sin(phi), GM = I_wp / V - BG, within 5 %."""
    model = model_of('type="box" size="0.2 0.2 0.05"', 500.0, terms="buoyancy", rho_air=0.0)
    data = mujoco.MjData(model)
    phi = math.radians(heel_deg)
    data.qpos[:7] = (0.0, 0.0, 0.0, math.cos(phi / 2), math.sin(phi / 2), 0.0, 0.0)
    mujoco.mj_forward(model, data)
    L = B = 0.4
    draft = 0.05
    vol = L * B * draft
    bm = (L * B**3 / 12) / vol
    bg = draft / 2  # B at half the draft below the waterline, G on it
    expected = -RHO * G * vol * (bm - bg) * math.sin(phi)
    torque = data.qfrc_passive[3]  # about body x, which is world x tilted by phi
    assert torque == pytest.approx(expected, rel=0.05)


def test_a_sphere_sinks_at_its_terminal_velocity():
    """sqrt(2 (m - rho V) g / (rho C_d A)), within 2 %."""
    r, cd = 0.05, 0.47
    model = model_of(f'type="sphere" size="{r}"', 2000.0, pos=(0, 0, -1), drag_coefficient=cd)
    z, data = heights(model, 4.0)
    mass, vol, area = float(model.body_mass[1]), 4 / 3 * math.pi * r**3, math.pi * r**2
    terminal = math.sqrt(2 * (mass - RHO * vol) * G / (RHO * cd * area))
    assert -data.qvel[2] == pytest.approx(terminal, rel=0.02)


def test_a_neutral_sphere_pushed_underwater_accelerates_at_f_over_m_plus_half_rho_v():
    r, force = 0.1, 2.0
    model = model_of(f'type="sphere" size="{r}"', RHO, pos=(0, 0, -1), terms="buoyancy added_mass")
    data = mujoco.MjData(model)
    data.xfrc_applied[1, 0] = force
    mujoco.mj_step(model, data, nstep=500)
    vol = 4 / 3 * math.pi * r**3
    expected = force / (RHO * vol + 0.5 * RHO * vol)
    assert data.qvel[0] / data.time == pytest.approx(expected, rel=0.02)
    assert abs(data.qpos[2] + 1.0) < 1e-6  # neutral: it does not rise or sink


def test_added_mass_far_heavier_than_the_body_stays_stable():
    """A hollow sphere 20x lighter than the water it displaces (m_a = 10 m) rises at
    (rho V - m) g / (m + rho V / 2): the last step's acceleration would blow up here."""
    r = 0.1
    model = model_of(f'type="sphere" size="{r}"', 50.0, pos=(0, 0, -5), terms="buoyancy added_mass")
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=200)
    vol, mass = 4 / 3 * math.pi * r**3, float(model.body_mass[1])
    expected = (RHO * vol - mass) * G / (mass + 0.5 * RHO * vol)
    assert data.qvel[2] / data.time == pytest.approx(expected, rel=0.02)
    assert 0.5 * RHO * vol / mass >= 10  # where a force from the last step's acceleration diverges
    mujoco.mj_step(model, data, nstep=800)  # 1 s: a steady, finite climb
    assert np.all(np.isfinite(data.qvel)) and data.qvel[2] > 0


def test_kirchhoff_motion_of_an_ellipsoid_conserves_its_kinetic_energy():
    """Neutral ellipsoid, no drag, tumbling: the added-mass forces (with their Coriolis and
    Munk terms) do no work, so 1/2 nu'(M + M_A) nu stays constant (m_a/m up to 1.7, with
    Lamb's coefficients from a second implementation). Within 0.2 % over 5 s: MuJoCo's own
    Euler step keeps a bare tumbling body's energy to 0.1 %."""
    model = model_of(
        'type="ellipsoid" size="0.3 0.1 0.05"', RHO, pos=(0, 0, -3), terms="buoyancy added_mass"
    )
    data = mujoco.MjData(model)
    data.qvel[:] = (0.4, -0.2, 0.1, 0.5, 1.0, -0.7)
    mujoco.mj_forward(model, data)
    mass, inertia = float(model.body_mass[1]), model.body_inertia[1]
    assert hydro.Readout(model).bodies() == [1]

    def velocities():  # in the ellipsoid's axes (its inertial frame)
        rot = data.ximat[1].reshape(3, 3)
        return rot.T @ data.qvel[:3], rot.T @ (data.xmat[1].reshape(3, 3) @ data.qvel[3:])

    v0, w0 = velocities()
    e = []
    for _ in range(20):
        mujoco.mj_step(model, data, nstep=250)
        e.append(velocities())
    lamb = _lamb_ellipsoid((0.3, 0.1, 0.05), RHO)
    m_eff = mass + lamb[:3]
    i_eff = np.asarray(inertia) + lamb[3:]
    ke0 = 0.5 * (m_eff @ v0**2 + i_eff @ w0**2)
    kes = [0.5 * (m_eff @ v**2 + i_eff @ w**2) for v, w in e]
    assert max(abs(k / ke0 - 1) for k in kes) < 2e-3
    assert np.ptp([w[0] for _, w in e]) > 0.1  # it really tumbles


def _lamb_ellipsoid(s, rho):
    """Lamb's added mass and inertia of an ellipsoid, by direct quadrature of his integrals
    (a second implementation of the plugin's Carlson R_D route)."""
    a, b, c = s
    lam = np.concatenate([[0.0], np.geomspace(1e-12, 1e10, 400001)])
    delta = np.sqrt((a * a + lam) * (b * b + lam) * (c * c + lam))
    ints = [np.trapezoid(1 / ((x * x + lam) * delta), lam) * a * b * c for x in (a, b, c)]
    al, be, ga = ints
    vol = 4 / 3 * math.pi * a * b * c
    out = [rho * vol * k / (2 - k) for k in (al, be, ga)]
    sq = (a * a, b * b, c * c)
    k = (al, be, ga)
    for i in range(3):
        j, m = (i + 1) % 3, (i + 2) % 3
        diff = sq[j] - sq[m]
        if abs(diff) < 1e-12 * (sq[j] + sq[m]):  # axisymmetric about i: no added inertia
            out.append(0.0)
            continue
        out.append(
            rho * vol / 5 * diff**2 * (k[m] - k[j]) / (2 * diff + (sq[j] + sq[m]) * (k[j] - k[m]))
        )
    return np.array(out)


def test_the_articulated_solve_agrees_with_the_lone_body_closed_form():
    """A child body (welded, 1e-9 kg) makes the ellipsoid articulated: the added mass is then
    solved through the mass matrix (hydro_added_tree.c, along the tree), and must move it as the
    closed form moves the lone body."""
    runs = []
    for child in (
        "",
        '<body name="c" pos="0.1 0 0">'
        '<geom size="0.01" mass="1e-9" contype="0" conaffinity="0"/></body>',
    ):
        hydro.load_plugin()
        xml = f"""<mujoco><worldbody><body name="b" pos="0 0 -3"><freejoint/>
          <geom type="ellipsoid" size="0.3 0.1 0.05" density="{RHO}"/>{child}</body>
          </worldbody></mujoco>"""
        spec = mujoco.MjSpec.from_string(xml)
        hydro.attach(spec, "b", terms="buoyancy added_mass linear_drag")
        model = spec.compile()
        data = mujoco.MjData(model)
        data.qvel[:] = (0.4, -0.2, 0.1, 0.5, 1.0, -0.7)
        mujoco.mj_step(model, data, nstep=2000)
        runs.append(np.concatenate([data.qpos, data.qvel]))
    np.testing.assert_allclose(runs[1], runs[0], rtol=0, atol=1e-7)


@pytest.mark.parametrize("depth", [0.0, 2.0])
def test_a_body_left_in_a_current_drifts_at_the_current_s_velocity(depth):
    """Current 0.5 m/s along x at the surface, 0.1 m/s less per metre of depth: a neutral
    sphere at rest is carried up to the current's speed at its depth. Quadratic drag closes
    the gap as u / (1 + k u t), k = rho C_d A / (2 (m + m_a)): within 2 % of that along the
    way, within 1 % of the current after 4 minutes."""
    r = 0.1
    model = model_of(
        f'type="sphere" size="{r}"',
        RHO,
        pos=(0, 0, -0.5 - depth),
        timestep=0.005,
        current=(0.5, 0.0, 0.0),
        current_shear=(0.1, 0.0, 0.0),
    )
    data = mujoco.MjData(model)
    u = 0.5 - 0.1 * (0.5 + depth)
    vol = 4 / 3 * math.pi * r**3
    k = RHO * math.pi * r * r / (2 * (RHO * vol + 0.5 * RHO * vol))
    for t in (2.0, 10.0, 240.0):
        mujoco.mj_step(model, data, nstep=round((t - data.time) / model.opt.timestep))
        assert u - data.qvel[0] == pytest.approx(u / (1 + k * u * t), rel=0.02, abs=1e-4)
    assert data.qvel[0] == pytest.approx(u, rel=0.01)
    assert abs(data.qvel[1]) < 1e-9


def test_a_small_sphere_floating_on_a_long_wave_heaves_with_its_amplitude():
    """a = 0.1 m, T = 8 s (wavelength 100 m) on a 5 cm floating sphere: heave amplitude a
    within 10 %."""
    model = model_of('type="sphere" size="0.05"', 500.0, timestep=0.002, waves=(0.1, 8.0, 0.0, 0.0))
    z, _ = heights(model, 40.0)
    last = z[-8000:, 2]  # the last 16 s: two periods
    amplitude = (last.max() - last.min()) / 2
    assert amplitude == pytest.approx(0.1, rel=0.1)


def _centroid_half_cylinder(r, h, theta):
    """Centroid, in the cylinder's frame, of the half of a cylinder below a plane through its
    centre whose upward normal makes angle theta with the axis, when the plane cuts only the
    side wall (r tan theta <= h): from z from -h to -x tan theta over the disc,
    x = -tan(theta) r^2 / (4 h), z = (tan^2(theta) r^2 / 4 - h^2) / (2 h)."""
    t = math.tan(theta)
    assert r * t <= h
    return np.array([-t * r * r / (4 * h), 0.0, (t * t * r * r / 4 - h * h) / (2 * h)])


@pytest.mark.parametrize("deg", [30.0, 60.0, 90.0])
def test_the_centre_of_buoyancy_of_a_rotated_half_submerged_cylinder(deg):
    """gz-sim #3892 gets this wrong for rotated shapes; here it matches the analytic centroid."""
    r, h = 0.1, 0.3
    model = model_of(f'type="cylinder" size="{r} {h}"', 500.0)
    data = mujoco.MjData(model)
    th = math.radians(deg)
    data.qpos[:7] = (0.0, 0.0, 0.0, math.cos(-th / 2), 0.0, math.sin(-th / 2), 0.0)
    mujoco.mj_forward(model, data)
    out = hydro.Readout(model).body(data, "b")
    rot = data.xmat[1].reshape(3, 3)
    up = rot.T @ np.array([0.0, 0.0, 1.0])
    assert up == pytest.approx([math.sin(th), 0.0, math.cos(th)], abs=1e-12)
    if deg == 90.0:
        local = np.array([-4 * r / (3 * math.pi), 0.0, 0.0])
    else:
        local = _centroid_half_cylinder(r, h, th)
    np.testing.assert_allclose(out.buoyancy_centre, rot @ local, atol=1e-9)
    assert out.volume == pytest.approx(math.pi * r * r * h, rel=1e-12)


def test_the_octorotor_sinks_in_geometric_mode_as_table_1_says():
    """In geometric immersion the vehicle's fluid geoms displace Table 1's V, so it is the
    paper's vehicle: rotors off and submerged it sinks at the terminal speed of its weight
    less its buoyancy against Table 1's heave drag, (m - rho V) g = rho D_P,z v^2 / 2
    (0.3467 m/s), upright (the centre of buoyancy d_e above the CoM)."""
    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.water import Water
    from huauv_mj.physics.model import load_model

    params = VehicleParams(water=Water(immersion="geometric"))
    params = params.replace(terms=params.terms.without("uncertainty"))
    model = load_model(params=params)
    data = mujoco.MjData(model)
    data.qpos[2] = -1.0
    data.qpos[3:7] = (math.cos(0.05), math.sin(0.05), 0.0, 0.0)  # tilted 0.1 rad: it rights
    mujoco.mj_forward(model, data)
    assert hydro.Readout(model).body(data, "huauv").fraction == 1.0
    net = (params.mass - RHO * params.volume) * params.gravity
    terminal = math.sqrt(net / (0.5 * RHO * params.drag_linear[2]))
    for _ in range(4000):
        mujoco.mj_step(model, data)
    assert data.qvel[2] == pytest.approx(-terminal, rel=0.01)
    assert 1.0 - 2.0 * (data.qpos[4] ** 2 + data.qpos[5] ** 2) > math.cos(0.01)  # under 0.6 deg
    assert abs(data.qpos[3] - 1.0) < 1e-6  # level


def _two_trees(first: str, second: str):
    """The bodies' MJCF in that order, all in the water (buoyancy and added mass)."""
    hydro.load_plugin()
    xml = f"""<mujoco><option timestep="0.001"/><worldbody>{first}{second}</worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "world", subtree=True, terms="buoyancy added_mass")
    return spec.compile()


_ARM = """<body name="a" pos="1 0 -2"><freejoint/>
  <geom type="capsule" size="0.05 0.2" density="900"/>
  <body name="a2" pos="0 0 0.25"><joint name="hinge" type="hinge" axis="1 0 0"/>
    <geom type="box" size="0.1 0.05 0.02" density="800"/></body></body>"""
_ELLIPSOID = """<body name="b" pos="0 0 -3"><freejoint/>
  <geom type="ellipsoid" size="0.3 0.1 0.05" density="1000"/></body>"""


def _motion(model, body: str, seconds: float = 1.0) -> np.ndarray:
    """``body``'s free joint's qpos and qvel every 0.1 s, from a tumble (and a swinging
    hinge, where there is one)."""
    data = mujoco.MjData(model)
    kicks = {"a": (0.1, 0.2, -0.3, 1.0, -0.5, 0.3), "b": (0.4, -0.2, 0.1, 0.5, 1.0, -0.7)}
    for name, kick in kicks.items():
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0:
            adr = model.jnt_dofadr[model.body(name).jntadr[0]]
            data.qvel[adr : adr + 6] = kick
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "hinge") >= 0:
        data.qvel[model.jnt_dofadr[model.joint("hinge").id]] = 2.0
    j = model.body(body).jntadr[0]
    qa, va = model.jnt_qposadr[j], model.jnt_dofadr[j]
    out = []
    for _ in range(round(seconds / 0.1)):
        mujoco.mj_step(model, data, nstep=100)
        out.append(np.r_[data.qpos[qa : qa + 7], data.qvel[va : va + 6]])
    return np.array(out)


def _kinetic_energy(model, data) -> float:
    """The bodies' kinetic energy and the fluid's, 1/2 nu' M_A nu for each body in the water
    (nu: its twist at its CoM in its inertial frame, from MuJoCo's own jacobians)."""
    mass = np.empty((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    energy = 0.5 * data.qvel @ mass @ data.qvel
    jacp, jacr = np.empty((3, model.nv)), np.empty((3, model.nv))
    for b in hydro.Readout(model).bodies():
        mujoco.mj_jac(model, data, jacp, jacr, data.xipos[b], b)
        rot = data.ximat[b].reshape(3, 3)
        nu = np.r_[rot.T @ (jacp @ data.qvel), rot.T @ (jacr @ data.qvel)]
        energy += 0.5 * nu @ hydro.added_mass_matrix(model, data, model.body(b).name) @ nu
    return float(energy)


def test_the_joint_space_added_mass_solve_agrees_with_the_lone_bodys_closed_form():
    """An articulated body in the water makes the plugin solve the added mass in joint space
    for every body, along its tree. A free ellipsoid beside it (its dofs after the arm's, or
    before them) moves as it does alone, where its 6 x 6 closed form solves it, to 1e-12 over
    1 s of tumbling; and the arm moves the same whichever side of its dofs the ellipsoid's
    lie."""
    alone = _motion(_two_trees(_ELLIPSOID, ""), "b")
    beside = _motion(_two_trees(_ARM, _ELLIPSOID), "b")
    before = _motion(_two_trees(_ELLIPSOID, _ARM), "b")
    assert np.abs(beside - alone).max() < 1e-12 and np.abs(before - alone).max() < 1e-12
    assert np.abs(alone[-1] - alone[0]).max() > 0.1  # it did tumble
    arm_first = _motion(_two_trees(_ARM, _ELLIPSOID), "a")
    arm_second = _motion(_two_trees(_ELLIPSOID, _ARM), "a")
    assert np.abs(arm_first - arm_second).max() < 1e-12
    assert np.abs(arm_first - _motion(_two_trees(_ARM, ""), "a")).max() < 1e-12


_STAR = """<body name="s" pos="0 0 -3"><freejoint/>
  <geom type="box" size="0.15 0.1 0.05" density="1000"/>
  <body name="s1" pos="0.2 0 0"><joint name="s1" type="hinge" axis="0 1 0"/>
    <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03" density="1000"/>
    <body name="s2" pos="0.25 0 0"><joint type="hinge" axis="0 0 1"/>
      <geom type="ellipsoid" size="0.1 0.04 0.02" density="1000"/></body></body>
  <body name="s3" pos="-0.2 0 0"><joint name="s3" type="ball"/>
    <geom type="cylinder" fromto="0 0 0 -0.2 0 0" size="0.04" density="1000"/>
    <body name="s4" pos="-0.25 0 0"><joint type="hinge" axis="1 0 0"/>
      <geom type="box" size="0.05 0.08 0.01" density="1000"/></body></body></body>"""


def test_a_branched_neutral_body_keeps_its_and_the_fluids_kinetic_energy():
    """A free torso with two limbs, one on a hinge and one on a ball joint, each with a
    hinged part beyond: neutral, no drag, deep, tumbling fast (up to 2 rad/s at the joints).
    The added mass is solved along a branched tree (siblings, and a body of three dofs
    between others), and its forces do no work: under RK4 the bodies' and the fluid's
    kinetic energy stays constant within 1e-4 over 2 s (2e-6 here, the bare bodies' 2e-11),
    while the limbs trade energy with the torso. (Under Euler it is not kept as well:
    docs/limitations.md.)"""
    hydro.load_plugin()
    xml = f"""<mujoco><option timestep="0.001" integrator="RK4"><flag contact="disable"/>
      </option><worldbody>{_STAR}</worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "s", subtree=True, terms="buoyancy added_mass")
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qvel[:] = np.linspace(-1.5, 2.0, model.nv)
    mujoco.mj_step(model, data)  # the matrices as a step uses them
    first = _kinetic_energy(model, data)
    hinge = model.jnt_dofadr[model.joint("s1").id]
    start = data.qvel[hinge]
    energies = []
    for _ in range(20):
        mujoco.mj_step(model, data, nstep=100)
        energies.append(_kinetic_energy(model, data))
    assert max(abs(e / first - 1) for e in energies) < 1e-4
    assert abs(data.qvel[hinge] - start) > 0.1  # the limb traded energy with the rest


def _limb(inner: str) -> str:
    """A free torso out of the fluid with a hinged limb in it (``inner`` beyond its first
    part), and a free ball beside, in no fluid at all."""
    return f"""<body name="t" pos="0 0 -3"><freejoint/>
      <geom type="box" size="0.2 0.1 0.05" density="500"/>
      <body name="l1" pos="0.25 0 0"><joint type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03" density="1000"/>{inner}</body>
      </body><body name="o" pos="2 0 -3"><freejoint/><geom type="sphere" size="0.1"/></body>"""


_WELDED = """<body name="w" pos="0.22 0 0"><geom type="sphere" size="0.04" density="3000"/>
  <body name="l2" pos="0.05 0 0"><joint type="hinge" axis="0 0 1"/>
    <geom type="ellipsoid" size="0.1 0.04 0.02" density="1000"/></body></body>"""
_MERGED = """<geom type="sphere" size="0.04" pos="0.22 0 0" density="3000"/>
  <body name="l2" pos="0.27 0 0"><joint type="hinge" axis="0 0 1"/>
    <geom type="ellipsoid" size="0.1 0.04 0.02" density="1000"/></body>"""


@pytest.mark.parametrize("integrator", ["Euler", "RK4"])
def test_a_welded_part_inside_a_limb_moves_as_the_same_limb_with_it_merged(integrator):
    """A limb in the water under a torso that is not, a ball beside in no fluid at all, no
    gravity, the added mass alone. In the limb, a heavy part welded between its two hinged
    parts (a body without dofs, which the plugin counts with the part above it) moves as the
    model with that part's geom on the part above: 1e-10 over 2 s of tumbling. And the
    bodies' and the fluid's kinetic energy is kept, under RK4 to 1e-6 (9e-9 here)."""
    runs = []
    for inner in (_WELDED, _MERGED):
        hydro.load_plugin()
        xml = f"""<mujoco><option timestep="0.001" integrator="{integrator}" gravity="0 0 0">
          <flag contact="disable"/></option><worldbody>{_limb(inner)}</worldbody></mujoco>"""
        spec = mujoco.MjSpec.from_string(xml)
        hydro.attach(spec, "l1", subtree=True, terms="added_mass")
        model = spec.compile()
        data = mujoco.MjData(model)
        data.qvel[:] = np.linspace(-1.5, 2.0, model.nv)
        mujoco.mj_step(model, data)
        first, energies, qpos = _kinetic_energy(model, data), [], [data.qpos.copy()]
        for _ in range(20):
            mujoco.mj_step(model, data, nstep=100)
            qpos.append(data.qpos.copy())
            energies.append(_kinetic_energy(model, data) / first - 1)
        runs.append(np.array(qpos))
    welded, merged = runs
    assert np.abs(welded - merged).max() < 1e-10
    assert np.abs(merged[-1] - merged[0]).max() > 1.0  # it did tumble
    if integrator == "RK4":  # the merged model's rows are the bodies _kinetic_energy reads
        assert max(abs(e) for e in energies) < 1e-6


def test_an_articulated_neutral_body_keeps_its_and_the_fluids_kinetic_energy():
    """The arm of the test above, neutral (each body of the water's density, buoyed at its
    CoM), no drag, deep, its hinge swinging as it tumbles: the added-mass forces solved in
    joint space do no work, so the bodies' and the fluid's kinetic energy stays constant, as
    for the lone ellipsoid (within 0.2 % over 2 s; the fluid's share is most of it). Each body's
    twist comes from MuJoCo's own jacobian, so a body whose solve left out a dof that moves
    it (its parent's) would be pushed by forces that do work."""
    arm = _ARM.replace('density="900"', 'density="1000"').replace('density="800"', 'density="1000"')
    model = _two_trees(arm.replace('pos="1 0 -2"', 'pos="0 0 -3"'), "")
    data = mujoco.MjData(model)
    data.qvel[:6] = (0.1, 0.2, -0.3, 1.0, -0.5, 0.3)
    data.qvel[6] = 2.0
    mujoco.mj_step(model, data)  # the matrices as a step uses them
    mass = np.empty((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    first, bodies = _kinetic_energy(model, data), 0.5 * data.qvel @ mass @ data.qvel
    energies = []
    for _ in range(20):
        mujoco.mj_step(model, data, nstep=100)
        energies.append(_kinetic_energy(model, data))
    assert max(abs(e / first - 1) for e in energies) < 2e-3
    assert first - bodies > 0.3 * first  # the fluid's share is no rounding error
    assert abs(data.qvel[6] - 2.0) > 0.1  # the hinge's speed traded energy with the rest
