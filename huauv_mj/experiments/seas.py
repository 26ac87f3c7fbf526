"""Crossing the surface in irregular seas: each controller's takeoff (water-to-air) and dive
(air-to-water) success rate against the significant wave height (``huauv seas``).

For each Hs in :data:`HEIGHTS`, a long-crested Pierson-Moskowitz sea (JONSWAP with gamma = 1)
of 64 components with the fully developed wind sea's peak period (:func:`peak_period`), and
``draws`` seeded draws: the sea's phases, the start's horizontal offset (uniform in a square
of one peak wavelength) and the heading (uniform). The octorotor is immersed by its geoms
(:data:`IMMERSION`), with every rotor surface effect on, Lambda off (the sea is the
disturbance) and no sensor noise but the surface sensor's (:data:`SURFACE_NOISE`, read by the
wave-aware law alone). :data:`CONTROLLERS`: the paper's three and the wave-aware crossing
(:mod:`controllers.wave`).

Beyond the wind-sea relation, :func:`run` with ``steepness`` maps each Hs against the peak
steepness Hs / lambda_p (Tp from it: :func:`steep_period`), :data:`MAP_HEIGHTS` x
:data:`MAP_STEEPNESS` by default (``huauv seas --map``; :func:`write_map`).

A crossing succeeds when it reaches the other medium and holds (within :data:`BAND` of the set
point from some time <= :data:`SETTLE_BY` to the end of the run), never tilts past
:data:`MAX_TILT`, and never falls back: once its CoM is :data:`CLEAR` past the local surface on
the far side, it never returns to the near side of it. The energy is the rotors' ideal induced
energy, sum of T^1.5 / sqrt(2 rho A) over time (momentum theory: aerial rotors in air, screws in
water, A the disc of the model's radius), a lower bound of what the motors would draw.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from controllers import PAPER_CONTROLLERS
from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.core.rotor_effects import ROTOR_EFFECTS, RotorEffects
from huauv_mj.core.vehicles import info
from huauv_mj.core.water import G, Sea, Water
from huauv_mj.experiments import campaign, scenarios, tables
from huauv_mj.physics import hydro
from huauv_mj.physics.model import load_model
from huauv_mj.sim.batch import Vehicle
from huauv_mj.sim.sensing import SensorNoise

__all__ = ["CONTROLLERS", "HEIGHTS", "CROSSINGS", "MAP_HEIGHTS", "MAP_STEEPNESS",
           "SURFACE_NOISE", "Draw", "draw", "peak_period", "peak_wavelength", "run",
           "sea_water", "steep_period", "summary", "write", "write_map"]  # fmt: skip

HEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)  # significant wave heights [m]
PIECES = 20  # batches a campaign is run in, one step of its progress bar each
MAP_HEIGHTS = tuple(round(0.1 * i, 1) for i in range(1, 11))  # the map's Hs, 0.1 to 1 m
MAP_STEEPNESS = tuple(0.01 * i for i in range(1, 9))  # its peak steepness Hs / lambda_p
CONTROLLERS = (*PAPER_CONTROLLERS, "wave")
# the range finder's (or pressure sensor's) noise on the height above the local surface: the
# other readings exact, so the paper's laws, which do not read it, run as without noise
SURFACE_NOISE = SensorNoise(surface=0.02)  # m
CROSSINGS = ("water-to-air", "air-to-water")
DURATION = 10.0  # s per run
SETTLE_BY = 8.0  # s: holding the set point from then on at the latest
BAND = 0.2  # m: "at the set point", 5 % of the 4 m step
MAX_TILT = 60.0  # deg
CLEAR = 0.25  # m past the local surface: across
LOG_RATE = 20.0  # Hz of the records' logs
# the fluid geoms against the local surface (the paper's vehicle: Table 1's V and d_e
# submerged), so that the waves' slopes tilt it and their pressure pushes it; "blend" is the
# paper's model (eq. 5's blend at the CoM against the local surface), which feels no slope.
IMMERSION = "geometric"


def peak_period(hs: float) -> float:
    """The fully developed wind sea's peak period [s] for significant height ``hs`` [m]:
    Pierson and Moskowitz (1964), Hs = 0.21 U^2 / g and w_p = 0.877 g / U (U the wind at
    19.5 m), so Tp = 2 pi / 0.877 sqrt(Hs / (0.21 g)), about 5.0 sqrt(Hs)."""
    return 2.0 * math.pi / 0.877 * math.sqrt(hs / (0.21 * G))


def peak_wavelength(hs: float) -> float:
    """The deep-water wavelength [m] of :func:`peak_period`: g Tp^2 / (2 pi)."""
    tp = peak_period(hs)
    return G * tp * tp / (2.0 * math.pi)


def steep_period(hs: float, steepness: float) -> float:
    """The peak period [s] of a sea of Hs ``hs`` [m] and peak steepness Hs / lambda_p:
    lambda_p = g Tp^2 / (2 pi), so Tp = sqrt(2 pi Hs / (g steepness))."""
    return math.sqrt(2.0 * math.pi * hs / (G * steepness))


def sea_water(hs: float, sea_seed: int, immersion: str = IMMERSION, tp: float | None = None,
              ) -> Water:  # fmt: skip
    """The water of a crossing at Hs ``hs``: the seeded long-crested Pierson-Moskowitz sea
    (JONSWAP, gamma 1, 64 components; peak period ``tp``, by default the wind sea's,
    :func:`peak_period`) and every rotor surface effect."""
    tp = peak_period(hs) if tp is None else tp
    waves = Sea(hs, tp, 1.0, 0.0, 0.0, 64, sea_seed).waves() if hs > 0 else ()
    return Water(immersion=immersion, waves=waves, rotor_effects=RotorEffects(ROTOR_EFFECTS))


@dataclass(frozen=True)
class Draw:
    index: int
    sea_seed: int
    offset: tuple[float, float]  # m, added to the start and the set point
    heading: float  # rad


def draw(index: int, seed: int, hs: float, steepness: float | None = None) -> Draw:
    """Draw ``index`` of the campaign seeded ``seed`` at Hs ``hs`` (and a peak steepness, on
    the map; else the wind sea's): independent of the others."""
    key = [seed, index, round(hs * 1000)] + ([round(steepness * 1e4)] if steepness else [])
    rng = np.random.default_rng(np.random.SeedSequence(key))
    if steepness:
        wavelength = hs / steepness
    else:
        wavelength = peak_wavelength(hs) if hs > 0 else G / (2.0 * math.pi)  # Tp 1 s in calm
    dx, dy = (float(v) for v in rng.uniform(-0.5, 0.5, 2) * wavelength)
    return Draw(index, int(rng.integers(2**31)), (dx, dy), float(rng.uniform(0, 2 * math.pi)))


def _vehicle(controller: str, crossing: str, hs: float, d: Draw, immersion: str = IMMERSION,
             tp: float | None = None):  # fmt: skip
    sc = scenarios.get(crossing)
    offset = (d.offset[0], d.offset[1], 0.0)
    start, ref = scenarios.turned(sc.start, sc.reference(), offset, d.heading, carried=True)
    water = sea_water(hs, d.sea_seed, immersion, tp)
    params = VehicleParams(terms=ForceTerms(uncertainty=False), water=water)
    return Vehicle(controller, ref, DURATION, params, start, SURFACE_NOISE, d.index)


@functools.lru_cache(maxsize=4)  # the six runs of a draw share their sea
def _surface_of(params: VehicleParams) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A model and data of ``params``' water, to read its surface (hydro.surface)."""
    model = load_model(params=params, textures=False)
    return model, mujoco.MjData(model)


def _energy(log, model: mujoco.MjModel, params: VehicleParams) -> float:
    """The rotors' ideal induced energy [J]: sum over rotors of T^1.5 / sqrt(2 rho A) dt."""
    t, thrust = log["t"], np.abs(log["rotor_thrust"])
    n = thrust.shape[1]
    radius = np.array([model.site_size[model.actuator(i).trnid[0], 0] for i in range(n)])
    rho = np.where(np.arange(n) < n // 2, params.rho_air, params.rho_water)
    power = (thrust**1.5 / np.sqrt(2.0 * rho * math.pi * radius**2)).sum(axis=1)
    return float(np.sum(power[:-1] * np.diff(t)))


def evaluate(outcome, vehicle: Vehicle, crossing: str) -> dict:
    """A run's record: success, why not, the settling time, the peak tilt and the energy."""
    if outcome.cause is not None:
        return {"success": False, "why": f"diverged: {outcome.cause}", "settling_s": math.inf,
                "peak_tilt_deg": math.nan, "energy_j": math.nan}  # fmt: skip
    log = outcome.log
    model, data = _surface_of(vehicle.params)
    body = info(vehicle.params).body
    t, pos = log["t"], log["pos"]
    eta = np.array([hydro.surface(model, data, body, p[None, :2], tt)[0][0]
                    for tt, p in zip(t, pos)])  # fmt: skip
    side = np.sign(scenarios.get(crossing).segments[-1].setpoint[2])  # +1: to the air
    rel = side * (pos[:, 2] - eta)  # > 0: the far side
    across = np.nonzero(rel > CLEAR)[0]
    fell_back = across.size > 0 and bool(np.any(rel[across[0] :] < 0.0))
    goal = np.array([vehicle.reference(float(tt)).pos for tt in t])
    off = np.linalg.norm(pos - goal, axis=1) > BAND
    settling = float(t[np.nonzero(off)[0][-1] + 1]) if off[-1] == 0 and off.any() else (
        0.0 if not off.any() else math.inf)  # fmt: skip
    w, x, y, z = log["quat"].T
    tilt = np.degrees(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))
    peak = float(tilt.max())
    why = None
    if peak > MAX_TILT:
        why = f"tilted {peak:.0f} deg"
    elif across.size == 0:
        why = "never crossed"
    elif fell_back:
        why = "fell back across the surface"
    elif settling > SETTLE_BY:
        why = "did not hold the set point"
    return {"success": why is None, "why": why, "settling_s": settling, "peak_tilt_deg": peak,
            "energy_j": _energy(log, model, vehicle.params)}  # fmt: skip


def run(
    controllers,
    draws: int,
    seed: int = 0,
    heights=HEIGHTS,
    immersion: str = IMMERSION,
    nthread: int = 0,
    steepness=None,
    progress: bool = True,
) -> list[dict]:
    """Every controller x crossing x sea state x draw, on the campaigns' engine
    (:func:`~huauv_mj.experiments.campaign.run_pieces`); records. The sea states: each of
    ``heights`` with the wind sea's peak period, or, with ``steepness`` (peak steepnesses
    Hs / lambda_p), each height at each steepness."""
    states = [(hs, None) for hs in heights] if steepness is None else [
        (hs, st) for hs in heights for st in steepness]  # fmt: skip
    keys = []
    for hs, st in states:
        tp = steep_period(hs, st) if st else (peak_period(hs) if hs > 0 else None)
        for i in range(draws):
            d = draw(i, seed, hs, st)
            for c in controllers:
                for crossing in CROSSINGS:
                    keys.append((c, crossing, hs, tp, d))

    def record(key: tuple, vehicle: Vehicle, outcome) -> dict:
        c, crossing, hs, tp, d = key
        rec = {
            "controller": c,
            "crossing": crossing,
            "hs_m": hs,
            "tp_s": tp,
            "steepness": hs / (G * tp * tp / (2.0 * math.pi)) if tp else 0.0,
            "draw": d.index,
            "sea_seed": d.sea_seed,
            "offset_m": list(d.offset),
            "heading_rad": d.heading,
        }
        return rec | evaluate(outcome, vehicle, crossing)

    piece = max(1, -(-len(keys) // PIECES))  # the runs in PIECES batches, a bar step each
    return campaign.run_pieces(keys, lambda key: _vehicle(*key[:3], key[4], immersion, key[3]),
                               record, piece, "seas", progress, nthread, LOG_RATE)  # fmt: skip


def summary(records: list[dict]) -> list[dict]:
    """One row per controller x crossing x Hs: the success rate with its Wilson 95 % interval,
    and the medians of the settling time (successes), the peak tilt and the energy."""
    rows = []
    groups: dict[tuple, list[dict]] = {}
    for r in records:
        key = (r["controller"], r["crossing"], r["hs_m"], r["tp_s"], r["steepness"])
        groups.setdefault(key, []).append(r)
    for (c, crossing, hs, tp, steep), rs in groups.items():
        k, n = sum(r["success"] for r in rs), len(rs)
        lo, hi = tables.wilson(k, n)
        ok = [r["settling_s"] for r in rs if r["success"]]
        rows.append({
            "controller": c, "crossing": crossing, "hs_m": hs,
            "tp_s": round(tp, 2) if tp else 0.0, "steepness": round(steep, 4), "runs": n,
            "success": k / n, "wilson_lo": lo, "wilson_hi": hi,
            "settling_s": float(np.median(ok)) if ok else math.nan,
            "peak_tilt_deg": float(np.nanmedian([r["peak_tilt_deg"] for r in rs])),
            "energy_j": float(np.nanmedian([r["energy_j"] for r in rs])),
        })  # fmt: skip
    return rows


COLUMNS = ("controller", "crossing", "hs_m", "tp_s", "steepness", "runs", "success",
           "wilson_lo", "wilson_hi", "settling_s", "peak_tilt_deg", "energy_j")  # fmt: skip


def markdown(rows: list[dict]) -> str:
    """The table: one line per crossing x controller x Hs."""
    titles = ("crossing", "controller", "Hs [m]", "Tp [s]", "runs", "success [95 % CI]",
              "settling, median [s]", "peak tilt, median [deg]", "energy, median [J]")  # fmt: skip
    order = sorted(rows, key=lambda r: (r["crossing"], r["controller"], r["hs_m"]))
    cells = [(r["crossing"], r["controller"], f"{r['hs_m']:.1f}", f"{r['tp_s']:.2f}",
              str(r["runs"]), f"{100 * r['success']:.0f} % [{100 * r['wilson_lo']:.0f}, "
              f"{100 * r['wilson_hi']:.0f}]", f"{r['settling_s']:.1f}",
              f"{r['peak_tilt_deg']:.0f}", f"{r['energy_j']:.0f}") for r in order]  # fmt: skip
    return tables.to_markdown(titles, cells)


def plot(rows: list[dict], path) -> None:
    """Success against Hs, one line per controller, a panel per crossing, with the intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from huauv_mj.core.files import atomic_write

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for ax, crossing in zip(axes, CROSSINGS):
        for c in sorted({r["controller"] for r in rows}):
            rs = sorted((r for r in rows if r["controller"] == c and r["crossing"] == crossing),
                        key=lambda r: r["hs_m"])  # fmt: skip
            hs = [r["hs_m"] for r in rs]
            p = np.array([r["success"] for r in rs]) * 100
            err = np.array([[r["success"] - r["wilson_lo"], r["wilson_hi"] - r["success"]]
                            for r in rs]).T * 100  # fmt: skip
            ax.errorbar(hs, p, yerr=err, marker="o", capsize=3, label=c)
        ax.set(title=crossing, xlabel="significant wave height Hs [m]", ylim=(-5, 105))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("success [%] (Wilson 95 %)")
    axes[0].legend()
    fig.tight_layout()
    atomic_write(path, lambda f: fig.savefig(f, dpi=110, format="png"))
    plt.close(fig)


def write(records: list[dict], out) -> list[dict]:
    """``seas.md``, ``seas.csv``, ``seas.png`` and ``records.json`` under ``out``."""
    import json
    from pathlib import Path

    from huauv_mj.core.files import atomic_write
    from huauv_mj.experiments.sweep import json_ready

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = summary(records)
    text = markdown(rows)
    csv = tables.to_csv(rows, COLUMNS, lambda v: repr(v) if isinstance(v, float) else str(v))
    atomic_write(out / "seas.md", lambda f: f.write(text.encode()))
    atomic_write(out / "seas.csv", lambda f: f.write(csv.encode()))
    data = json.dumps(json_ready(records), indent=1)
    atomic_write(out / "records.json", lambda f: f.write(data.encode()))
    plot(rows, out / "seas.png")
    return rows


def plot_map(rows: list[dict], path) -> None:
    """Success over Hs x steepness, a panel per controller and crossing."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from huauv_mj.core.files import atomic_write

    names = sorted({r["controller"] for r in rows})
    heights = sorted({r["hs_m"] for r in rows})
    steeps = sorted({r["steepness"] for r in rows})
    fig, axes = plt.subplots(len(CROSSINGS), len(names), figsize=(3.1 * len(names), 5.6),
                             sharex=True, sharey=True, squeeze=False)  # fmt: skip
    for i, crossing in enumerate(CROSSINGS):
        for j, c in enumerate(names):
            grid = np.full((len(steeps), len(heights)), np.nan)
            for r in rows:
                if r["controller"] == c and r["crossing"] == crossing:
                    grid[steeps.index(r["steepness"]), heights.index(r["hs_m"])] = r["success"]
            ax = axes[i][j]  # a cell per sea state, labelled by its values (any spacing)
            image = ax.imshow(100 * grid, origin="lower", aspect="auto", vmin=0, vmax=100,
                              cmap="RdYlGn")  # fmt: skip
            every = max(1, round(len(heights) / 5))  # about five labels a row
            labels = [f"{h:g}" if n % every == 0 else "" for n, h in enumerate(heights)]
            ax.set_xticks(range(len(heights)), labels, fontsize=7)
            ax.set_yticks(range(len(steeps)), [f"{100 * st:g}" for st in steeps], fontsize=7)
            ax.set_title(f"{c}, {crossing}", fontsize=9)
            if i == len(CROSSINGS) - 1:
                ax.set_xlabel("Hs [m]")
            if j == 0:
                ax.set_ylabel("steepness Hs / $\\lambda_p$ [%]")
    fig.colorbar(image, ax=axes, label="success [%]", shrink=0.8)
    atomic_write(path, lambda f: fig.savefig(f, dpi=100, format="png"))
    plt.close(fig)


def write_map(records: list[dict], out) -> list[dict]:
    """``seas_map.csv``, ``seas_map.png`` and ``records.json`` under ``out``."""
    import json
    from pathlib import Path

    from huauv_mj.core.files import atomic_write
    from huauv_mj.experiments.sweep import json_ready

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = sorted(summary(records), key=lambda r: (r["crossing"], r["controller"], r["hs_m"],
                                                   r["steepness"]))  # fmt: skip
    csv = tables.to_csv(rows, COLUMNS, lambda v: repr(v) if isinstance(v, float) else str(v))
    atomic_write(out / "seas_map.csv", lambda f: f.write(csv.encode()))
    data = json.dumps(json_ready(records), indent=1)
    atomic_write(out / "records.json", lambda f: f.write(data.encode()))
    plot_map(rows, out / "seas_map.png")
    return rows
