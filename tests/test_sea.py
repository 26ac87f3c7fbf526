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


def test_the_surface_a_step_uses_is_the_seas_own_bits():
    """The plugin keeps the surface at the last points a step asked for (by their exact x, y
    and t) and answers a repeat from it: the CoM's surface in its outputs equals the sea
    evaluated afresh (hydro.surface, no memory) bit for bit, over steps of a moving vehicle
    with its rotors in the sea."""
    import mujoco
    import numpy as np

    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.rotor_effects import ROTOR_EFFECTS, RotorEffects
    from huauv_mj.core.water import Sea, Water
    from huauv_mj.physics import hydro
    from huauv_mj.physics.model import load_model

    water = Water(immersion="geometric", waves=Sea(0.5, 4.0, 3.3, 0.0, 10.0, 64).waves(),
                  rotor_effects=RotorEffects(effects=ROTOR_EFFECTS))  # fmt: skip
    model = load_model(params=VehicleParams(water=water))
    data = mujoco.MjData(model)
    data.qpos[:3] = (0.0, 0.0, 0.05)
    data.qvel[:6] = (0.3, -0.2, 0.1, 0.5, -0.4, 0.2)
    data.ctrl[:] = 0.4
    body = model.body("huauv").id
    for _ in range(200):
        mujoco.mj_step(model, data)
        for _ in range(2):  # the second time every point of the step is a repeat
            mujoco.mj_forward(model, data)
            com = data.xipos[body]
            eta, _ = hydro.surface(model, data, "huauv", np.array(com[:2]), data.time)
            assert hydro.Readout(model).body(data, "huauv").surface == float(eta) - com[2]
