"""Irregular seas: a seeded JONSWAP spectrum as Airy components, its statistics in a long
record of the plugin's own surface, its seed, and the ``--sea`` option."""

import math

import mujoco
import numpy as np
import pytest

from huauv_mj.cli import main
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.water import Sea
from huauv_mj.physics import hydro


def _surface_model(sea: Sea) -> tuple[mujoco.MjModel, mujoco.MjData]:
    xml = """<mujoco><worldbody><body name="b" pos="0 0 -5"><freejoint/>
      <geom type="sphere" size="0.1"/></body></worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    numbers = [x for w in sea.waves() for x in (w.amplitude, w.period, w.heading, w.phase)]
    hydro.attach(spec, "b", waves=numbers)
    model = spec.compile()
    return model, mujoco.MjData(model)


def _record(sea: Sea, seconds: float, dt: float, xy=(0.0, 0.0)) -> np.ndarray:
    model, data = _surface_model(sea)
    return np.array(
        [
            hydro.surface(model, data, "b", np.array([xy]), t)[0][0]
            for t in np.arange(0, seconds, dt)
        ]
    )


def test_a_long_record_has_the_seas_significant_height_and_peak():
    """Three hours of the plugin's surface at a point: 4 sqrt(m0) within 5 % of Hs, and the
    record's spectral peak within one component bin of 1 / Tp."""
    sea = Sea(hs=0.4, tp=3.5, gamma=3.3, spread=10.0, components=128, seed=7)
    dt = 0.25
    eta = _record(sea, 3 * 3600.0, dt)
    assert abs(4.0 * eta.std() - sea.hs) <= 0.05 * sea.hs, 4.0 * eta.std()
    power = np.abs(np.fft.rfft(eta - eta.mean())) ** 2
    freqs = np.fft.rfftfreq(len(eta), dt)
    peak = freqs[np.argmax(power)]
    _, dw = sea.frequencies()
    assert abs(peak - 1.0 / sea.tp) <= dw / (2.0 * math.pi), (peak, 1.0 / sea.tp)


def test_the_plugin_surface_is_the_sum_of_the_components():
    """A second implementation: eta = sum a cos(k (x cos h + y sin h) - w t + phase), deep
    water, 200 components (beyond the former limit of 32)."""
    sea = Sea(hs=0.3, tp=4.0, spread=20.0, components=200, seed=3)
    model, data = _surface_model(sea)
    xy = np.array([[0.3, -1.2], [5.0, 2.0]])
    for t in (0.0, 1.7, 60.0):
        got, _ = hydro.surface(model, data, "b", xy, t)
        want = np.zeros(len(xy))
        for w in sea.waves():
            omega = 2 * math.pi / w.period
            k = omega**2 / 9.81
            along = xy[:, 0] * math.cos(w.heading) + xy[:, 1] * math.sin(w.heading)
            want += w.amplitude * np.cos(k * along - omega * t + w.phase)
        np.testing.assert_allclose(got, want, atol=1e-12)


def test_the_same_seed_gives_the_same_sea_and_spreading_spreads():
    a, b = Sea(0.3, 3.0, seed=5, spread=15.0), Sea(0.3, 3.0, seed=5, spread=15.0)
    assert a.waves() == b.waves()
    assert a.waves() != Sea(0.3, 3.0, seed=6, spread=15.0).waves()
    assert {w.heading for w in Sea(0.3, 3.0, direction=0.4).waves()} == {0.4}
    headings = np.array(
        [w.heading for w in Sea(0.3, 3.0, direction=0.4, spread=2.0, components=400).waves()]
    )
    assert abs(np.angle(np.exp(1j * headings).mean()) - 0.4) < 0.1  # the mean direction
    assert 0.3 < np.abs(np.angle(np.exp(1j * (headings - 0.4)))).mean() < 1.2  # spread out
    assert Sea(0.0, 3.0).waves()[0].amplitude == 0.0


@pytest.mark.parametrize(
    "value, word",
    [("-1,3", "Hs"), ("0.3,0", "Tp"), ("0.3,3,0.5", "gamma"), ("0.3,3,3.3,0,200", "spreading")],
)
def test_a_bad_sea_exits_2_and_names_the_value(capsys, value, word):
    with pytest.raises(SystemExit) as exit_:
        main(["run", "air-to-surface", f"--sea={value}"])
    assert exit_.value.code == 2
    assert word in capsys.readouterr().err


def test_a_sea_checks_its_own_parameters():
    with pytest.raises(ParameterError, match="components"):
        Sea(0.3, 3.0, components=0)
    with pytest.raises(ParameterError, match="Hs"):
        Sea(-0.1, 3.0)


def _moving_in_the_sea():
    """The vehicle just above the still level of a 64-component sea, moving, its rotors'
    surface effects on: (model, data)."""
    import mujoco

    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.rotor_effects import ROTOR_EFFECTS, RotorEffects
    from huauv_mj.core.water import Sea, Water
    from huauv_mj.physics.model import load_model

    water = Water(immersion="geometric", waves=Sea(0.5, 4.0, 3.3, 0.0, 10.0, 64).waves(),
                  rotor_effects=RotorEffects(effects=ROTOR_EFFECTS))  # fmt: skip
    model = load_model(params=VehicleParams(water=water))
    data = mujoco.MjData(model)
    data.qpos[:3] = (0.0, 0.0, 0.05)
    data.qvel[:6] = (0.3, -0.2, 0.1, 0.5, -0.4, 0.2)
    data.ctrl[:] = 0.4
    return model, data


def test_the_surface_a_step_uses_is_the_seas_own_bits():
    """The plugin keeps the surface at the points asked for lately (by their exact x, y and
    t) and answers a repeat from it: the CoM's surface in its outputs equals the sea
    evaluated afresh (hydro.surface, no memory) bit for bit, over steps of a moving vehicle
    with its rotors in the sea."""
    import mujoco
    import numpy as np

    from huauv_mj.physics import hydro

    model, data = _moving_in_the_sea()
    body = model.body("huauv").id
    for _ in range(200):
        mujoco.mj_step(model, data)
        for _ in range(2):  # the second time every point of the step is a repeat
            mujoco.mj_forward(model, data)
            com = data.xipos[body]
            eta, _ = hydro.surface(model, data, "huauv", np.array(com[:2]), data.time)
            assert hydro.Readout(model).body(data, "huauv").surface == float(eta) - com[2]


def test_a_state_evaluated_again_takes_its_surface_from_the_memo():
    """The vehicle moving at the surface of a 64-component sea, its rotors' effects on, for
    200 steps: each state's first mj_forward evaluates the sea at every point it asks for
    (some dozens, more than a memo of sixteen answers would hold); mj_forward again at that
    state and mj_step from it evaluate it again at under 1 % of those (a point misses only
    where more of a state's points than a set holds share one); the same positions a quarter
    second later are new points, and their forces are those of a memo that holds nothing."""
    import mujoco
    from native_counts import afresh

    model, data = _moving_in_the_sea()

    def evaluations() -> int:
        return afresh(data)[0]

    firsts = repeats = 0
    for _ in range(200):
        before = evaluations()
        mujoco.mj_forward(model, data)
        first = evaluations()
        mujoco.mj_forward(model, data)
        mujoco.mj_step(model, data)
        firsts, repeats = firsts + first - before, repeats + evaluations() - first
    assert firsts > 16 * 200 and repeats <= 0.01 * firsts, (firsts, repeats)
    mujoco.mj_forward(model, data)
    before = evaluations()
    data.time += 0.25
    mujoco.mj_forward(model, data)
    assert evaluations() - before > 16
    fresh = mujoco.MjData(model)  # its memo empty: every point evaluated afresh
    mujoco.mj_copyData(fresh, model, data)
    mujoco.mj_forward(model, fresh)
    assert (fresh.qfrc_passive == data.qfrc_passive).all()
    assert (fresh.plugin_state == data.plugin_state).all()


def test_the_seas_sine_and_cosine_are_libms_to_a_unit_in_the_last_place():
    """The plugin's sin and cos of a wave phase (one reduction for both, fdlibm's kernels)
    against libm (Python's math), on phases from a step's range to a long run's: within
    2.3e-16, one unit in the last place of 1; beyond 1.6e6 rad it is libm's own."""
    import ctypes

    from huauv_mj.physics.plugin_lib import lib

    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-4, 4, 50_000), rng.uniform(-2e4, 2e4, 50_000),
                        rng.uniform(-1.5e6, 1.5e6, 20_000), [0.0, -0.0, math.pi / 4,
                        math.pi / 2, math.pi, 1e6 * math.pi, 2e6, -3e7]])  # fmt: skip
    s, c = np.empty_like(x), np.empty_like(x)
    f = lib().huauv_hydro_sincos
    f.argtypes = [ctypes.c_int] + [ctypes.POINTER(ctypes.c_double)] * 3
    as_ptr = lambda a: a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))  # noqa: E731
    f(len(x), as_ptr(x), as_ptr(s), as_ptr(c))
    want_s = np.array([math.sin(v) for v in x])
    want_c = np.array([math.cos(v) for v in x])
    assert np.abs(s - want_s).max() <= 2.3e-16 and np.abs(c - want_c).max() <= 2.3e-16
    beyond = np.abs(x) >= 1.6e6
    assert (s[beyond] == want_s[beyond]).all() and (c[beyond] == want_c[beyond]).all()


def test_the_seas_exponential_is_libms_to_a_unit_in_the_last_place():
    """The plugin's e^{k z} of the orbital motion's decay against libm, over a depth's range
    and beyond: within one unit in the last place (relative 2.3e-16), and held at e^-700."""
    import ctypes

    from huauv_mj.physics.plugin_lib import lib

    rng = np.random.default_rng(6)
    x = np.concatenate([rng.uniform(-40, 0, 100_000), rng.uniform(-700, 700, 20_000),
                        [0.0, -1e-300, math.log(2), -745.0, -1e4]])  # fmt: skip
    y = np.empty_like(x)
    f = lib().huauv_hydro_exp
    f.argtypes = [ctypes.c_int] + [ctypes.POINTER(ctypes.c_double)] * 2
    f(len(x), *(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in (x, y)))
    inside = np.abs(x) <= 700
    want = np.array([math.exp(v) for v in x[inside]])
    assert (np.abs(y[inside] - want) <= 2.3e-16 * want).all()
    assert (y[~inside] == math.exp(-700.0)).all() and y[-5] == 1.0  # e^0


@pytest.mark.parametrize("start", [0.0, 3e6])  # 3e6 s: every phase past 1.6e6 rad, libm's
def test_a_few_components_one_at_a_time_give_the_chunked_loops_bits(start):
    """A sea of fewer than four components runs them one at a time (the water's motion:
    each over a step's points, the CoM and the wet geoms, several points at once), a larger
    one in loops over several components at once: the same arithmetic. Three waves, and the
    same three with a fourth of zero amplitude (which adds exact zeros, so only the loops
    differ), give the same surface and the same forces on a submerged ring of 20 spheres
    (more points than one pass takes; orbital drag, the waves' inertia force), bit for bit,
    over 300 steps, and so with phases past the reduction's range (libm's sine there)."""
    waves = [0.2, 4.0, 0.0, 0.3, 0.1, 2.5, 0.7, 1.1, 0.05, 1.5, 2.0, 2.2]
    ring = "".join(
        f'<geom type="sphere" size="0.04" density="1100" pos="{0.3 * math.cos(a):.6f} '
        f'{0.3 * math.sin(a):.6f} {0.05 * math.sin(3 * a):.6f}"/>'
        for a in np.linspace(0.0, 2.0 * math.pi, 20, endpoint=False)
    )

    def run(numbers: list[float]) -> tuple[np.ndarray, np.ndarray]:
        xml = f"""<mujoco><worldbody><body name="b" pos="0.2 -0.1 -0.4"><freejoint/>
          {ring}</body></worldbody></mujoco>"""
        spec = mujoco.MjSpec.from_string(xml)
        hydro.attach(spec, "b", waves=numbers, wave_inertia=1.0)
        model = spec.compile()
        data = mujoco.MjData(model)
        data.qvel[:6] = (0.2, -0.1, 0.05, 0.3, 0.1, -0.2)
        data.time = start
        forces = []
        for _ in range(300):
            mujoco.mj_step(model, data)
            forces.append(data.qfrc_passive.copy())
        xy = np.random.default_rng(0).uniform(-3.0, 3.0, (50, 2))
        eta, grad = hydro.surface(model, data, "b", xy, start + 12.3)
        return np.array(forces), np.concatenate([eta, grad.ravel()])

    few, with_zero = run(waves), run(waves + [0.0, 3.0, 1.0, 0.4])
    assert np.array_equal(few[1], with_zero[1])
    assert np.array_equal(few[0], with_zero[0])
    assert np.abs(few[0]).max() > 1.0  # the sea pushes it
