"""Added mass that creates no energy: with drag off, a body crossing the surface keeps (or
loses) its energy, counted as the rigid body's kinetic and potential energy, the buoyancy's
potential and the fluid's kinetic energy T_A = 1/2 nu' M_A nu; and a box in pure heave turns
at +-a with added mass on."""

import math

import mujoco
import numpy as np
import pytest

from huauv_mj.physics import hydro

RHO, G, DT = 1000.0, 9.81, 0.001
SHAPES = {  # geom attributes, and the height of the bottom below the centre [m]
    "box": ('type="box" size="0.1 0.08 0.06"', 0.06),
    "sphere": ('type="sphere" size="0.08"', 0.08),
    "capsule": ('type="capsule" size="0.05 0.08" euler="0 90 0"', 0.05),
}


def _model(shape: str, z: float, terms: str, density: float = 300.0) -> mujoco.MjModel:
    geom, _ = SHAPES[shape]
    xml = f"""<mujoco><option timestep="{DT}" density="0"/><worldbody>
      <body name="b" pos="0 0 {z}"><freejoint/><geom {geom} density="{density}"/></body>
    </worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "b", terms=terms, rho_air=0.0)
    return spec.compile()


def energy(
    model: mujoco.MjModel, data: mujoco.MjData, body: str = "b", rho_air: float = 0.0
) -> tuple[float, float]:
    """(total, potential): the body's kinetic and gravitational energy, the buoyancy's
    potential -g (rho_w V_sub z_sub + rho_a V_dry z_dry) (still water at z = 0) and T_A, in
    joules."""
    b = model.body(body).id
    mass, inertia = float(model.body_mass[b]), model.body_inertia[b]
    rot = data.ximat[b].reshape(3, 3)
    vel = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, b, vel, 0)
    w, v = rot.T @ vel[:3], rot.T @ vel[3:]  # inertial frame, at the CoM
    out = hydro.Readout(model).body(data, body)
    coef = hydro.coefficients(model, data, body)
    nu = np.concatenate([v, w])
    m_a = hydro.added_mass_matrix(model, data, body)  # blended by the immersion found
    kinetic = 0.5 * (mass * v @ v + w @ (inertia * w)) + 0.5 * nu @ m_a @ nu
    whole = (data.xipos[b] + rot @ np.array(coef["centre_of_buoyancy"]))[2] * coef["volume"]
    dry = whole - out.volume * out.buoyancy_centre[2]  # V_dry z_dry
    buoyancy = -G * (RHO * out.volume * out.buoyancy_centre[2] + rho_air * dry)
    potential = mass * G * data.xipos[b][2] + buoyancy
    return kinetic + potential, potential


def _run(model, seconds, every=0.05, data=None, **how):
    data = data or mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    totals, potentials = [], []
    for _ in range(round(seconds / every)):
        e, u = energy(model, data, **how)
        totals.append(e)
        potentials.append(u)
        mujoco.mj_step(model, data, nstep=round(every / DT))
    return data, np.array(totals), np.array(potentials)


@pytest.mark.parametrize("start", ["half_submerged", "dropped_1m"])
@pytest.mark.parametrize("shape", SHAPES)
def test_with_drag_off_the_energy_never_grows(shape, start):
    bottom = SHAPES[shape][1]
    z = 0.0 if start == "half_submerged" else 1.0 + bottom
    model = _model(shape, z, "buoyancy added_mass")
    data, totals, potentials = _run(model, 60.0)
    assert np.isfinite(data.qpos).all()
    swing = potentials.max() - potentials.min()
    assert swing > 0.1 * abs(totals[0] - potentials.min())  # it moved through the surface
    assert totals[-1] <= totals[0] + 0.005 * swing, (totals[0], totals[-1], swing)
    # and never on the way (the integrator's own first-order ripple is below 1 % of it)
    assert totals.max() <= totals[0] + 0.02 * swing, (totals[0], totals.max(), swing)


def test_a_box_in_pure_heave_turns_at_plus_minus_a_with_added_mass():
    """A box of density 300 (at rest with 30 % submerged) released 5 cm above its rest
    height, free: with the energy conserved it turns at +-5 cm about the rest
    height, and its period is the linear one, 2 pi sqrt((m + M_A) / (rho g A_w))."""
    half = (0.1, 0.1, 0.1)
    rest = half[2] - 0.3 * 2 * half[2]  # the centre's height at rest
    xml = f"""<mujoco><option timestep="{DT}" density="0"/><worldbody>
      <body name="b" pos="0 0 {rest + 0.05}"><freejoint/>
      <geom type="box" size="{half[0]} {half[1]} {half[2]}" density="300"/></body>
    </worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "b", terms="buoyancy added_mass", rho_air=0.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    zs = []
    for _ in range(round(10.0 / DT)):
        mujoco.mj_step(model, data)
        zs.append(data.qpos[2] - rest)
    zs = np.array(zs)
    assert zs.max() == pytest.approx(0.05, abs=5e-4)
    assert zs.min() == pytest.approx(-0.05, abs=5e-4)
    ups = np.nonzero((zs[:-1] < 0) & (zs[1:] >= 0))[0] * DT
    added = 0.3 * hydro.coefficients(model, data, "b")["added_mass"][2]  # blended by immersion
    area = 4 * half[0] * half[1]
    linear = 2 * math.pi * math.sqrt((model.body_mass[1] + added) / (RHO * G * area))
    assert np.mean(np.diff(ups)) == pytest.approx(linear, rel=0.05)


def test_the_fraction_rate_is_the_rate_of_immersion_along_the_motion():
    """A box sinking at 0.5 m/s through still water: f = depth / height, so df/dt =
    0.5 / 0.12 m; tilted and turning, the rate agrees with f one step on, less f now."""
    model = _model("box", 0.0, "buoyancy added_mass")
    data = mujoco.MjData(model)
    data.qvel[2] = -0.5
    mujoco.mj_forward(model, data)
    out = hydro.Readout(model).body(data, "b")
    assert out.fraction_rate == pytest.approx(0.5 / 0.12, rel=1e-9)
    data.qpos[3:7] = (0.96, 0.2, 0.1, 0.16) / np.linalg.norm((0.96, 0.2, 0.1, 0.16))
    data.qvel[:] = (0.1, 0.0, -0.3, 0.5, -0.4, 0.2)
    mujoco.mj_forward(model, data)
    rate = hydro.Readout(model).body(data, "b").fraction_rate
    now = hydro.Readout(model).body(data, "b").fraction
    mujoco.mj_step(model, data)  # one step on: the state the difference predicted, to O(dt^2)
    mujoco.mj_forward(model, data)
    later = hydro.Readout(model).body(data, "b").fraction
    assert rate == pytest.approx((later - now) / DT, rel=0.05)


@pytest.mark.parametrize("z", [0.0, 1.0])
def test_the_octorotor_in_geometric_mode_gains_no_energy_crossing_the_surface(z):
    """Its plates carry 236 kg of heave added mass on a 1.6 kg body: released at the surface
    or dropped from 1 m, rotors off, drag off, it never gains energy."""
    from huauv_mj.core.params import ForceTerms, VehicleParams
    from huauv_mj.core.water import Water
    from huauv_mj.physics.model import load_model

    terms = ForceTerms(linear_drag=False, angular_drag=False, uncertainty=False)
    params = VehicleParams(water=Water(immersion="geometric"), terms=terms)
    model = load_model(params=params)
    model.opt.timestep = DT
    data = mujoco.MjData(model)
    data.qpos[2] = z
    _, totals, potentials = _run(model, 30.0, data=data, body="huauv", rho_air=1.225)
    swing = potentials.max() - potentials.min()
    assert swing > 1.0  # it fell through the surface
    assert totals[-1] <= totals[0] + 0.005 * swing, (totals[0], totals[-1], swing)
    assert totals.max() <= totals[0] + 0.02 * swing, (totals[0], totals.max(), swing)


@pytest.mark.parametrize("start", ["half_submerged", "dropped_1m"])
@pytest.mark.parametrize("shape", SHAPES)
def test_with_every_term_on_a_floater_comes_to_rest_at_archimedes_volume(shape, start):
    """Drag and the heave radiation damping on (the default): within 30 s it is at rest,
    |qvel| < 1e-2, its mean submerged volume over the last 5 s within 1 % of m / rho_w."""
    bottom = SHAPES[shape][1]
    model = _model(shape, 0.0 if start == "half_submerged" else 1.0 + bottom, "all")
    data = mujoco.MjData(model)
    read, vols = hydro.Readout(model), []
    for i in range(round(30.0 / DT)):
        mujoco.mj_step(model, data)
        if i >= round(25.0 / DT):
            vols.append(read.body(data, "b").volume)
    archimedes = model.body_mass[1] / RHO
    assert np.abs(data.qvel).max() < 1e-2
    assert abs(np.mean(vols) - archimedes) <= 0.01 * archimedes


def test_the_radiation_damping_is_haskinds_long_wave_estimate_for_a_box():
    """A box floating at draft T, heaving at w_z, terms buoyancy and radiation: the vertical
    force beyond buoyancy is -B w_z / (1 + B dt / m), B = rho w^3 A^2 exp(-2 k T) / (2 g),
    w^2 = rho g A / m, k = w^2 / g, with A its exact waterplane 2a x 2b."""
    a, b, c, draft, w_z = 0.1, 0.08, 0.06, 0.04, 0.3
    geom = f'<geom type="box" size="{a} {b} {c}" density="300"/>'
    xml = f"""<mujoco><option timestep="{DT}" density="0"/><worldbody>
      <body name="b" pos="0 0 {c - draft}"><freejoint/>{geom}</body>
    </worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "b", terms="buoyancy radiation", rho_air=0.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qvel[2] = w_z
    mujoco.mj_forward(model, data)
    area, mass = 4 * a * b, float(model.body_mass[1])
    buoyancy = RHO * G * area * draft
    w2 = RHO * G * area / mass
    damp = RHO * w2**1.5 * area**2 * math.exp(-2 * w2 / G * draft) / (2 * G)
    want = -damp * w_z / (1 + damp * DT / mass)
    np.testing.assert_allclose(data.qfrc_passive[2] - buoyancy, want, rtol=1e-4)


@pytest.mark.parametrize("z", [0.0, 1.0])
def test_the_octorotor_in_geometric_mode_enters_and_sinks_steadily(z):
    """Rotors off, every term on (added mass, radiation, the surface's entry): dropped at the
    surface or from 1 m, it goes under whole and sinks at Table 1's terminal speed, its
    energy drained by the drag with no bounce: the added mass's entry neither stops it nor
    throws it back."""
    from huauv_mj.core.params import ForceTerms, VehicleParams
    from huauv_mj.core.water import Water
    from huauv_mj.physics.model import load_model

    params = VehicleParams(water=Water(immersion="geometric"), terms=ForceTerms(uncertainty=False))
    model = load_model(params=params)
    model.opt.timestep = DT
    data = mujoco.MjData(model)
    data.qpos[2] = z
    read = hydro.Readout(model)
    for _ in range(round(8.0 / DT)):
        mujoco.mj_step(model, data)
        assert data.qvel[2] < 0.05  # never thrown back up
    net = (params.mass - RHO * params.volume) * params.gravity
    terminal = math.sqrt(net / (0.5 * RHO * params.drag_linear[2]))
    assert read.body(data, "huauv").fraction == 1.0
    assert data.qvel[2] == pytest.approx(-terminal, rel=0.01)
    assert np.abs(data.qvel[3:]).max() < 1e-3


def _warnings(data: mujoco.MjData) -> int:
    return sum(int(data.warning[i].number) for i in range(int(mujoco.mjtWarning.mjNWARNING)))


@pytest.mark.parametrize("terms", ["all", "buoyancy added_mass"])
@pytest.mark.parametrize("how", ["dropped_2m", "up_at_3m_s", "down_at_3m_s"])
@pytest.mark.parametrize("shape", SHAPES)
def test_entry_and_exit_at_speed_stay_finite_without_a_warning(shape, how, terms):
    """Dropped from 2 m, or pushed through the surface at 3 m/s from 0.5 m below or above
    (with drag, and without it): 10 s later the state is finite and MuJoCo has warned of
    nothing; without drag the energy has not grown (0.5 % of the potential swing)."""
    z, vz = {"dropped_2m": (2.0, 0.0), "up_at_3m_s": (-0.5, 3.0), "down_at_3m_s": (0.5, -3.0)}[how]
    model = _model(shape, z, terms)
    data = mujoco.MjData(model)
    data.qvel[2] = vz
    data, totals, potentials = _run(model, 10.0, data=data)
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    assert _warnings(data) == 0
    if terms != "all":
        swing = potentials.max() - potentials.min()
        assert totals[-1] <= totals[0] + 0.005 * swing


def test_the_octorotor_takes_off_from_the_water_in_geometric_mode_without_a_warning():
    """Robust backstepping's water-to-air takeoff with the geometric fluid (every term, the
    plates' 236 kg of heave added mass): finite, no MuJoCo warning, and it leaves the water."""
    from huauv_mj.core.water import Water
    from huauv_mj.experiments import runs

    _, sim = runs.simulation("water-to-air", "robust", 8.0, 0, True, False, Water("geometric"))
    sim.run(8.0)
    z = sim.data.qpos[2]
    assert np.isfinite(sim.data.qpos).all() and z > 0.5, z
    assert _warnings(sim.data) == 0
