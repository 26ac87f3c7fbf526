"""The waves' inertia force (Froude-Krylov) on submerged bodies, against linear wave theory in
deep water: eta = a cos(k x - w t), w^2 = g k, orbits of radius a e^{-k d} at depth d.

A sphere's added-mass coefficient is C_a = 1/2 (Lamb). Without the inertia force a neutrally
buoyant sphere would move with C_a / (1 + C_a) = 1/3 of the water (the added mass alone);
with it, the total force rho V (1 + C_a) Du/Dt makes it ride the water's orbit."""

import math

import mujoco
import numpy as np
import pytest

from huauv_mj.core.water import Sea
from huauv_mj.physics import hydro

RHO, G = 1000.0, 9.81
R = 0.1  # the sphere's radius [m]
VOL = 4.0 / 3.0 * math.pi * R**3
CA = 0.5


def _sphere(waves, *, mass=RHO * VOL, depth=1.0, inertia=1.0, drag=True, gravity=True,
            rk4=False, terms=None) -> mujoco.MjModel:  # fmt: skip
    hydro.load_plugin()
    terms = terms or ("all" if drag else "all -linear_drag -angular_drag")
    flat = " ".join(f"{x:.17g}" for w in waves for x in w)
    integrator, flag = "RK4" if rk4 else "Euler", "enable" if gravity else "disable"
    xml = f"""<mujoco>
      <option timestep="0.001" gravity="0 0 -9.81" density="0" integrator="{integrator}">
        <flag gravity="{flag}"/>
      </option>
      <extension><plugin plugin="huauv.fluid"><instance name="water">
        <config key="waves" value="{flat}"/><config key="terms" value="{terms}"/>
        <config key="wave_inertia" value="{inertia}"/>
      </instance></plugin></extension>
      <worldbody><body name="ball" pos="0 0 {-depth}"><freejoint/><plugin instance="water"/>
        <geom type="sphere" size="{R}" mass="{mass}"/></body></worldbody>
    </mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def _fit(t, y, w):
    """Amplitude and phase of y(t) = c + v t + A cos(w t - phase), least squares."""
    x = np.stack([np.ones_like(t), t, np.cos(w * t), np.sin(w * t)], axis=1)
    c = np.linalg.lstsq(x, y, rcond=None)[0]
    return math.hypot(c[2], c[3]), math.atan2(c[3], c[2])


def _free_neutral_sphere(a, period, depth, periods, inertia, drag=True):
    """A neutrally buoyant sphere started on its orbit (at its top, moving with the water):
    times, positions and velocities (RK4, 1 ms)."""
    w = 2 * math.pi / period
    k = w * w / G
    radius = a * math.exp(-k * depth)
    model = _sphere([(a, period, 0.0, 0.0)], depth=depth, inertia=inertia, drag=drag, rk4=True)
    data = mujoco.MjData(model)
    data.qpos[2] = -depth + radius  # eta's crest is over x = 0 at t = 0: the orbit's top
    data.qvel[0] = radius * w
    n = round(periods * period / model.opt.timestep)
    t, pos, vel = np.empty(n), np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        mujoco.mj_step(model, data)
        t[i], pos[i], vel[i] = data.time, data.qpos[:3], data.qvel[:3]
    return t, pos, vel, w, radius


@pytest.mark.parametrize("inertia", [1.0, 0.0])
def test_a_neutrally_buoyant_sphere_rides_the_orbit(inertia):
    """(a) a = 2 cm, T = 2 s, d = 1 m, every term on: over 10 periods the sphere's horizontal
    and vertical motion each have the orbit's radius a e^{-kd}, within 2 %; with the inertia
    force off, C_a / (1 + C_a) = 1/3 of it."""
    t, pos, _, w, radius = _free_neutral_sphere(0.02, 2.0, 1.0, 10, inertia)
    want = radius if inertia else radius * CA / (1 + CA)
    for axis in (0, 2):
        amp, _ = _fit(t, pos[:, axis], w)
        assert amp == pytest.approx(want, rel=0.02 if inertia else 0.05), axis


def _held_sphere(waves, depth, inertia=1.0, steps=4000):
    """The horizontal and vertical hydrodynamic force on a sphere held at depth ``depth``
    (drag off, gravity off): a sphere 10^6 times its displaced mass, whose acceleration times
    its mass is the force (it moves 1e-6 of the water's acceleration)."""
    mass = 1e6 * RHO * VOL
    model = _sphere(waves, mass=mass, depth=depth, inertia=inertia, drag=False, gravity=False)
    data = mujoco.MjData(model)
    t, force = np.empty(steps), np.empty((steps, 3))
    for i in range(steps):
        mujoco.mj_forward(model, data)
        t[i], force[i] = data.time, mass * data.qacc[:3]
        mujoco.mj_step(model, data)
    return t, force


def test_a_fixed_sphere_feels_the_inertia_force_a_quarter_period_ahead():
    """(b) a = 5 cm, T = 2 s, d = 1 m: the horizontal force on a fixed sphere has amplitude
    rho V (1 + C_a) w^2 a e^{-kd}, within 2 %, and leads the water's velocity there,
    u = a w e^{-kd} cos(w t), by a quarter period (pi / 2 within 2 %)."""
    a, period, depth = 0.05, 2.0, 1.0
    w = 2 * math.pi / period
    k = w * w / G
    t, force = _held_sphere([(a, period, 0.0, 0.0)], depth)
    amp, phase = _fit(t, force[:, 0], w)
    assert amp == pytest.approx(RHO * VOL * (1 + CA) * w * w * a * math.exp(-k * depth), rel=0.02)
    lead = (0.0 - phase + math.pi) % (2 * math.pi) - math.pi  # u's phase is 0
    assert lead == pytest.approx(math.pi / 2, rel=0.02)
    t, off = _held_sphere([(a, period, 0.0, 0.0)], depth, inertia=0.0)
    amp_off, _ = _fit(t, off[:, 0], w)
    assert amp_off == pytest.approx(amp * CA / (1 + CA), rel=0.02)  # the added mass's part


def test_in_a_jonswap_sea_the_force_is_the_sum_of_the_components():
    """(c) a seeded JONSWAP sea (Hs 0.3 m, Tp 4 s, 12 components) on a sphere held 1.5 m
    deep: each component alone gives its closed-form amplitude rho V (1 + C_a) w_i^2 a_i
    e^{-k_i d}, and the sea's horizontal force is their sum, within 2 % of its range."""
    sea = Sea(hs=0.3, tp=4.0, components=12, seed=4)
    waves = [(w.amplitude, w.period, w.heading, w.phase) for w in sea.waves()]
    depth, steps = 1.5, 3000
    t, total = _held_sphere(waves, depth, steps=steps)
    parts = np.zeros_like(total)
    for wave in waves:
        ti, fi = _held_sphere([wave], depth, steps=steps)
        om = 2 * math.pi / wave[1]
        amp, _ = _fit(ti, fi[:, 0], om)
        want = RHO * VOL * (1 + CA) * om * om * wave[0] * math.exp(-om * om / G * depth)
        assert amp == pytest.approx(want, rel=0.02)
        parts += fi
    np.testing.assert_allclose(total[:, 0], parts[:, 0], atol=0.02 * np.ptp(total[:, 0]))


@pytest.mark.parametrize("inertia", [1.0, 0.0])
def test_a_free_neutral_sphere_keeps_its_kinetic_energy(inertia):
    """(d) drag off, a = 2 cm, T = 2 s, d = 1 m: the mean kinetic energy over periods 91-100
    equals that over periods 1-10 within 2 % (the orbit neither grows nor decays); without
    the inertia force the sphere drifts off its orbit (at 2/3 of the water's first speed) and
    its energy does not hold."""
    t, _, vel, _, _ = _free_neutral_sphere(0.02, 2.0, 1.0, 100, inertia, drag=False)
    per = len(t) // 100
    energy = 0.5 * (vel**2).sum(axis=1)
    first, last = energy[: 10 * per].mean(), energy[-10 * per :].mean()
    if inertia:
        assert last == pytest.approx(first, rel=0.02)
    else:
        assert abs(last / first - 1) > 0.5


@pytest.mark.parametrize("phase", [0.0, math.pi / 4])  # under a crest; an eighth on
def test_the_force_is_continuous_as_a_sphere_is_lowered_through_a_wave(phase):
    """Lowered through a wave (a = 0.2 m, T = 3 s) where its phase is 0 (the crest) or pi/4, in
    1 mm steps, from clear of the water to a radius under it, the sphere's buoyancy and
    inertia force change by no more than the buoyancy's steepest slope allows, rho g pi r^2
    per metre: the inertia force follows the wet volume and its centroid, which move
    continuously. Submerged, the two are rho V (g + Du/Dt): Du_x/Dt = a w^2 e^{kz} sin psi,
    Du_z/Dt = -a w^2 e^{kz} cos psi + k a^2 w^2 e^{2kz}."""
    a, period = 0.2, 3.0
    w = 2 * math.pi / period
    k = w * w / G
    x = phase / k
    eta = a * math.cos(phase)
    model = _sphere([(a, period, 0.0, 0.0)], terms="buoyancy")  # no added mass or radiation
    data = mujoco.MjData(model)
    heights = np.arange(eta + 1.2 * R, eta - 3 * R - 1e-9, -0.001)
    force = []
    for z in heights:
        data.qpos[:3] = (x, 0.0, z)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        force.append(data.qfrc_passive[:3].copy())
    force = np.array(force)
    step = np.abs(np.diff(force, axis=0)).max(axis=0)
    bound = RHO * G * math.pi * R**2 * 0.001
    assert step[2] <= 1.05 * bound and step[0] <= 0.25 * bound
    z = heights[-1]
    ax = a * w * w * math.exp(k * z) * math.sin(phase)
    az = -a * w * w * math.exp(k * z) * math.cos(phase) + k * a * a * w * w * math.exp(2 * k * z)
    np.testing.assert_allclose(force[-1], RHO * VOL * np.array([ax, 0.0, G + az]),
                               rtol=0, atol=1e-9 * RHO * VOL * G)  # fmt: skip
    plain = _sphere([(a, period, 0.0, 0.0)], terms="buoyancy", inertia=0.0)
    data = mujoco.MjData(plain)
    data.qpos[:3] = (x, 0.0, z)
    mujoco.mj_forward(plain, data)
    assert data.qfrc_passive[2] == pytest.approx(RHO * VOL * G, rel=1e-9)  # buoyancy alone
    none = _sphere([(a, period, 0.0, 0.0)], terms="none")  # the pressure's terms off: none
    data = mujoco.MjData(none)
    data.qpos[:3] = (x, 0.0, z)
    mujoco.mj_forward(none, data)
    assert np.all(data.qfrc_passive[:3] == 0.0)


HULL = """<mujoco><worldbody><body name="hull"><freejoint/><geom type="sphere" size="0.1"/>
  </body></worldbody></mujoco>"""


@pytest.mark.parametrize(
    "value, why",
    [("-1", "must be >= 0"), ("nan", "not a finite number"), ("inf", "not a finite number")],
)
def test_a_bad_inertia_coefficient_fails_the_compile(compile_error, value, why):
    xml = HULL
    msg = compile_error(xml, {"wave_inertia": value})
    assert "wave_inertia" in msg and why in msg, msg


def test_wave_inertia_in_blend_mode_fails_the_compile(compile_error):
    xml = HULL
    msg = compile_error(xml, {"immersion": "blend", "wave_inertia": "1"})
    assert "wave_inertia" in msg and "geometric" in msg, msg


def test_on_dm_controls_fish_the_force_is_each_geoms_against_a_second_implementation():
    """dm_control's fish (a model nobody here wrote: five bodies, seven hinges under a free
    root), every geom in the water 1.5 m down in a 0.1 m, 2 s wave: the joint-space force the
    inertia term adds equals sum_k J_k' rho V_k Du/Dt(c_k), with each geom's closed-form volume
    at its centre and the wave's Du/Dt written here in numpy, to 1e-9."""
    import os

    import dm_control

    a, period, depth = 0.1, 2.0, 1.5
    w = 2 * math.pi / period
    k = w * w / G
    path = os.path.join(os.path.dirname(dm_control.__file__), "suite", "fish.xml")

    def passive(inertia: float):
        hydro.load_plugin()
        spec = mujoco.MjSpec.from_file(path)
        spec.option.density = spec.option.viscosity = 0.0
        hydro.attach(spec, "torso", subtree=True, geoms="all", terms="buoyancy",
                     waves=(a, period, 0.0, 0.0), wave_inertia=inertia)  # fmt: skip
        model = spec.compile()
        data = mujoco.MjData(model)
        data.qpos[2] = -depth
        data.time = 0.3
        mujoco.mj_forward(model, data)
        return model, data, data.qfrc_passive.copy()

    model, data, with_it = passive(1.0)
    _, _, without = passive(0.0)
    want = np.zeros(model.nv)
    for g in range(model.ngeom):
        b = model.geom_bodyid[g]
        if b == 0:
            continue
        s, t = model.geom_size[g], model.geom_type[g]
        vol = {int(mujoco.mjtGeom.mjGEOM_SPHERE): 4 / 3 * math.pi * s[0] ** 3,
               int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): 4 / 3 * math.pi * s[0] * s[1] * s[2],
               int(mujoco.mjtGeom.mjGEOM_BOX): 8 * s[0] * s[1] * s[2],
               int(mujoco.mjtGeom.mjGEOM_CAPSULE): math.pi * s[0] ** 2 * (2 * s[1] + 4 / 3 * s[0]),
               }[int(t)]  # fmt: skip
        x, _, z = data.geom_xpos[g]
        psi, e = k * x - w * data.time, math.exp(k * z)
        accel = np.array([a * w * w * e * math.sin(psi), 0.0,
                          -a * w * w * e * math.cos(psi) + k * a * a * w * w * e * e])  # fmt: skip
        qfrc = np.zeros(model.nv)
        mujoco.mj_applyFT(model, data, RHO * vol * accel, np.zeros(3), data.geom_xpos[g], b, qfrc)
        want += qfrc
    assert model.nv == 13 and np.abs(want).max() > 0.01
    np.testing.assert_allclose(with_it - without, want, rtol=0, atol=1e-9 * np.abs(want).max())


def test_each_of_more_parts_than_one_pass_takes_feels_its_own_force():
    """One body of 20 spheres (more wet parts than the plugin takes the water's motion at in
    one pass) 1.5 m down in a 0.1 m, 2 s wave: the force the inertia term adds equals
    sum_k rho V_k Du/Dt(c_k) applied at each centre c_k, the wave's Du/Dt written here in
    numpy, to 1e-9."""
    a, period, depth, r = 0.1, 2.0, 1.5, 0.05
    w = 2 * math.pi / period
    k = w * w / G
    angles = np.linspace(0.0, 2.0 * math.pi, 20, endpoint=False)
    spots = [(0.6 * math.cos(t), 0.4 * math.sin(t), 0.2 * math.sin(2 * t)) for t in angles]
    ring = "".join(f'<geom type="sphere" size="{r}" pos="{x:.6f} {y:.6f} {z:.6f}"/>'
                   for x, y, z in spots)  # fmt: skip

    def passive(inertia: float):
        xml = f"""<mujoco><option density="0"/><worldbody><body name="b" pos="0 0 {-depth}">
          <freejoint/>{ring}</body></worldbody></mujoco>"""
        spec = mujoco.MjSpec.from_string(xml)
        hydro.attach(spec, "b", terms="buoyancy", waves=(a, period, 0.0, 0.0),
                     wave_inertia=inertia)  # fmt: skip
        model = spec.compile()
        data = mujoco.MjData(model)
        data.time = 0.3
        mujoco.mj_forward(model, data)
        return model, data, data.qfrc_passive.copy()

    model, data, with_it = passive(1.0)
    _, _, without = passive(0.0)
    want, vol = np.zeros(model.nv), 4 / 3 * math.pi * r**3
    for g in range(model.ngeom):
        x, _, z = data.geom_xpos[g]
        psi, e = k * x - w * data.time, math.exp(k * z)
        accel = np.array([a * w * w * e * math.sin(psi), 0.0,
                          -a * w * w * e * math.cos(psi) + k * a * a * w * w * e * e])  # fmt: skip
        qfrc = np.zeros(model.nv)
        mujoco.mj_applyFT(model, data, RHO * vol * accel, np.zeros(3), data.geom_xpos[g], 1, qfrc)
        want += qfrc
    assert model.ngeom == 20 and np.abs(want).max() > 0.01
    np.testing.assert_allclose(with_it - without, want, rtol=0, atol=1e-9 * np.abs(want).max())
