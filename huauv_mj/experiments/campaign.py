"""Monte Carlo robustness campaigns: seeded plant samples, faults, one job per run.

A *sample* is one plant: each perturbed parameter is its nominal value times
``1 + spread * U(-1, 1)``, plus drawn faults. Its random stream is
``SeedSequence([seed, index])``, so sample ``i`` of a campaign is the same whatever else
runs, in whichever order or on whichever machine. Every sample runs against every chosen
controller and manoeuvre (a *job*); the controllers keep their nominal model (Table 1).

Faults drawn per sample:

* sensor noise: each of sigma_pos 5 mm, sigma_vel 1 cm/s, sigma_att 0.2 deg, sigma_rate
  0.01 rad/s scaled by one U(0, 1) draw;
* a one-control-period delay, with probability 1/2;
* one weakened rotor, with probability 1/2: a random rotor of the layer the manoeuvre ends in
  delivers k u with k ~ U(0.6, 0.9);
* first-order rotor lag, with probability 1/2: docs/paper-reading.md's realistic time constants
  (0.0125 s aerial, 0.05 s screws) times U(0.5, 2), for every rotor.

The sea (off by default, absolute rather than relative, from a stream of its own so that
switching it on changes none of the other draws): ``wave_height=H`` draws a linear wave of
height U(0, H) m, period ``WAVE_PERIOD`` and a heading U(0, 2 pi); ``current=C`` a surface
current of speed U(0, C) m/s and a heading U(0, 2 pi).

A job *succeeds* when the simulation completes (no NaN, stays in the world), never tilts past
90 deg, settles into the 2 % band (a step) and ends within 0.1 m of the set point (of the
reference, for the figure 8). A diverging simulation is a failed job with its cause and
time, not a crash.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field, fields
from typing import TypeVar

import numpy as np

from controllers import CONTROLLERS, Backstepping
from controllers.tuning import BacksteppingGains
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.progress import bar
from huauv_mj.core.water import Water, Wave
from huauv_mj.experiments import scenarios
from huauv_mj.experiments.runs import segment_metrics
from huauv_mj.sim.batch import BatchSimulation, Outcome, Vehicle
from huauv_mj.sim.log import Log
from huauv_mj.sim.profile import Profile, timed
from huauv_mj.sim.sensing import SensorNoise
from huauv_mj.sim.simulation import Simulation, SimulationDiverged

__all__ = [
    "DEFAULT_SPREADS",
    "SEA_SPREADS",
    "Job",
    "Sample",
    "batch_of",
    "draw",
    "job_record",
    "parse_spreads",
    "record",
    "records_of",
    "run_pieces",
    "spread_items",
    "run_job",
    "run_jobs",
    "vehicle",
]

T = TypeVar("T")

DEFAULT_SPREADS = {
    "mass": 0.1,
    "volume": 0.05,
    "inertia": 0.1,
    "drag_linear": 0.3,  # D_P
    "drag_angular": 0.3,  # D_zeta
    "cob_offset": 0.3,  # d_e
    "r_c": 0.3,
    "uncertainty_amplitude": 0.5,
    "uncertainty_frequency": 0.5,
}
SEA_SPREADS = {"wave_height": 0.0, "current": 0.0}  # m, m/s: the largest drawn; 0 is off
WAVE_PERIOD = 4.0  # s
NOISE = SensorNoise(pos=0.005, vel=0.01, euler=math.radians(0.2), omega=0.01)
# s: the rotor time constants of docs/paper-reading.md (RotorS, UUV Simulator)
LAG_AIR, LAG_WATER = 0.0125, 0.05
FINAL_TOLERANCE = 0.1  # m
MAX_TILT = 90.0  # deg


def spread_items(text: str | None, known: Iterable[str], what: str) -> dict[str, float]:
    """``"a=0.2,b=0.5"`` as {name: value}: unknown names (``what`` says of what) and values
    that are not numbers >= 0 raise ParameterError, naming them."""
    known, out = list(known), {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        name, sep, value = (part.strip() for part in item.partition("="))
        if name not in known:
            raise ParameterError(f"unknown {what} {name!r}; valid names: {', '.join(known)}")
        try:
            x = float(value) if sep else math.nan
        except ValueError:
            x = math.nan
        if not math.isfinite(x) or x < 0:
            raise ParameterError(f"spread {name}={value!r} must be a number >= 0")
        out[name] = x
    return out


def parse_spreads(text: str | None) -> dict[str, float]:
    """``"mass=0.2,r_c=0.5"`` over the defaults; unknown names and bad values raise."""
    given = spread_items(text, {**DEFAULT_SPREADS, **SEA_SPREADS}, "perturbation")
    for name, x in given.items():
        if x >= 1 and name in DEFAULT_SPREADS and not name.startswith("uncertainty"):
            raise ParameterError(f"spread {name}={x} must be < 1 (a physical value stays > 0)")
    return {**DEFAULT_SPREADS, **given}


@dataclass(frozen=True)
class Sample:
    index: int
    seed: int
    factors: dict[str, float]
    noise_level: float
    delay: int
    weak_rotor: int | None  # 0-3 aerial or 4-7 screw, counted within the end medium's layer
    weak_gain: float
    lag_level: float  # 0: no lag; else a multiple of docs/paper-reading.md's rotor time constants
    sea: dict = field(default_factory=dict)  # wave_height, wave_heading, current, current_heading


def draw(index: int, seed: int, spreads: dict[str, float]) -> Sample:
    """Sample ``index`` of the campaign seeded ``seed`` (independent of every other)."""
    sample_seed = int(np.random.SeedSequence([seed, index]).generate_state(1)[0])
    rng = np.random.default_rng(sample_seed)
    relative = {k: v for k, v in spreads.items() if k not in SEA_SPREADS}
    factors = {
        name: float(1.0 + s * rng.uniform(-1.0, 1.0)) for name, s in sorted(relative.items())
    }
    noise_level = float(rng.uniform())
    delay = int(rng.uniform() < 0.5)
    weak = rng.uniform() < 0.5
    rotor = int(rng.integers(0, 4))
    gain = float(rng.uniform(0.6, 0.9))
    lagged = rng.uniform() < 0.5
    lag = float(rng.uniform(0.5, 2.0))
    sea = {}
    if any(spreads.get(k, 0.0) > 0 for k in SEA_SPREADS):
        sea_rng = np.random.default_rng(np.random.SeedSequence([seed, index, 1]))
        height, wave_heading, speed, heading = sea_rng.uniform(size=4)
        sea = {
            "wave_height": float(height * spreads.get("wave_height", 0.0)),
            "wave_heading": float(wave_heading * 2 * math.pi),
            "current": float(speed * spreads.get("current", 0.0)),
            "current_heading": float(heading * 2 * math.pi),
        }
    return Sample(
        index,
        sample_seed,
        factors,
        noise_level,
        delay,
        rotor if weak else None,
        gain,
        lag if lagged else 0.0,
        sea,
    )


@dataclass(frozen=True)
class Job:
    sample: Sample
    controller: str
    manoeuvre: str
    duration: float | None = None
    overrides: dict = field(default_factory=dict)  # plant fields set after perturbation
    gains: dict = field(default_factory=dict)  # BacksteppingGains fields (backstepping laws)
    start_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, added to the start
    heading: float = 0.0  # rad: the start's yaw and the yaw set point

    @property
    def key(self) -> tuple[int, str, str]:
        return (self.sample.index, self.controller, self.manoeuvre)


def plant(job: Job) -> VehicleParams:
    """The perturbed, faulty plant of ``job`` (the controllers never see it)."""
    nominal = VehicleParams()
    changes: dict = {}
    for name, f in job.sample.factors.items():
        value = getattr(nominal, name)
        changes[name] = tuple(v * f for v in value) if isinstance(value, tuple) else value * f
    if job.sample.weak_rotor is not None:
        end_z = scenarios.get(job.manoeuvre).segments[-1].setpoint[2]
        rotor = job.sample.weak_rotor + (4 if end_z < 0 else 0)
        gains = [1.0] * 8
        gains[rotor] = job.sample.weak_gain
        changes["rotor_gain"] = tuple(gains)
    if job.sample.lag_level > 0:
        changes["rotor_lag_air"] = LAG_AIR * job.sample.lag_level
        changes["rotor_lag_water"] = LAG_WATER * job.sample.lag_level
    sea = job.sample.sea
    if sea.get("wave_height", 0.0) > 0 or sea.get("current", 0.0) > 0:
        waves = ()
        if sea["wave_height"] > 0:
            waves = (Wave(sea["wave_height"] / 2, WAVE_PERIOD, sea["wave_heading"]),)
        c, h = sea["current"], sea["current_heading"]
        changes["water"] = Water(waves=waves, current=(c * math.cos(h), c * math.sin(h), 0.0))
    changes.update(job.overrides)
    return nominal.replace(**changes)


def controller(job: Job) -> str | Backstepping:
    """The job's controller: its name, or a backstepping law with ``job.gains`` changed."""
    if not job.gains:
        return job.controller
    cls = CONTROLLERS.get(job.controller)
    if cls is None or not issubclass(cls, Backstepping):
        raise ParameterError(f"gain overrides need a backstepping law, not {job.controller!r}")
    known = {f.name for f in fields(BacksteppingGains)}
    unknown = sorted(set(job.gains) - known)
    if unknown:
        raise ParameterError(f"unknown gains {unknown}; valid: {', '.join(sorted(known))}")
    return cls(gains=BacksteppingGains(**job.gains))


def _scenario(job: Job) -> scenarios.Scenario:
    sc = scenarios.get(job.manoeuvre)
    return sc.truncated(job.duration) if job.duration is not None else sc


def vehicle(job: Job) -> Vehicle:
    """What ``job`` runs: its plant, controller, reference, start, noise, seed and delay."""
    s, sc = job.sample, _scenario(job)
    noise = SensorNoise(*(s.noise_level * v for v in asdict(NOISE).values()))
    start, reference = sc.start, sc.reference()
    if job.start_offset != (0.0, 0.0, 0.0) or job.heading != 0.0:
        start, reference = scenarios.turned(start, reference, job.start_offset, job.heading)
    return Vehicle(controller(job), reference, sc.duration, plant(job), start, noise,
                   s.seed, s.delay)  # fmt: skip


def record(job: Job, log: Log | None, cause: str | None = None, time: float | None = None) -> dict:
    """``job``'s record (a JSON-ready dict) from its log, or from where it diverged."""
    s = job.sample
    rec = {
        "sample": s.index,
        "seed": s.seed,
        "controller": job.controller,
        "manoeuvre": job.manoeuvre,
        "perturbation": s.factors,
        "faults": {
            "noise_level": s.noise_level,
            "delay_periods": s.delay,
            "weak_rotor": s.weak_rotor,
            "weak_gain": s.weak_gain if s.weak_rotor is not None else 1.0,
            "rotor_lag_air_s": LAG_AIR * s.lag_level,
            "rotor_lag_water_s": LAG_WATER * s.lag_level,
        },
        **({"sea": dict(s.sea)} if s.sea else {}),
        "overrides": dict(job.overrides),
        **(
            {"start_offset": list(job.start_offset), "heading": job.heading}
            if job.start_offset != (0.0, 0.0, 0.0) or job.heading != 0.0
            else {}
        ),
        **({"gains": dict(job.gains)} if job.gains else {}),
    }
    if cause is not None or log is None:
        return {**rec, "outcome": "failed", "success": False, "cause": cause,
                "time": time, "metrics": None}  # fmt: skip
    m = segment_metrics(_scenario(job), log, job.controller)[0]
    final = float(np.linalg.norm(log["pos"][-1] - log["ref_pos"][-1]))
    metrics = {k: v for k, v in asdict(m).items() if isinstance(v, float)}
    metrics["final_error_m"] = final
    why = None
    if m.max_tilt_deg > MAX_TILT:
        why = f"tumbled (tilt {m.max_tilt_deg:.0f} deg)"
    elif not math.isfinite(m.settling_s) and _scenario(job).segments:  # a step, not the 8
        why = "never settled in the 2 % band"
    elif final > FINAL_TOLERANCE:
        why = f"ended {final:.2f} m from the set point"
    return {**rec, "outcome": "completed", "success": why is None, "cause": why,
            "time": None, "metrics": metrics}  # fmt: skip


def run_job(job: Job) -> dict:
    """Run one job with :class:`~huauv_mj.sim.simulation.Simulation`; return its record.
    Divergence is data, not a crash."""
    v = vehicle(job)
    sim = Simulation(params=v.params, controller=v.controller, reference=v.reference,
                     start=v.start, noise=v.noise, seed=v.seed, delay=v.delay)  # fmt: skip
    try:
        log = sim.run(v.duration)
    except SimulationDiverged as exc:
        return record(job, None, exc.cause, exc.time)
    return record(job, log)


def run_jobs(jobs: list[Job], nthread: int = 0, profile: Profile | None = None) -> list[dict]:
    """Run ``jobs`` together on :class:`~huauv_mj.sim.batch.BatchSimulation`; their records,
    in order (each the record :func:`run_job` gives). ``profile`` takes the run's clocks."""
    return records_of(jobs, batch_of(jobs, nthread, profile).run(), profile)


def batch_of(jobs: list[Job], nthread: int = 0, profile: Profile | None = None) -> BatchSimulation:
    """The :class:`~huauv_mj.sim.batch.BatchSimulation` that runs ``jobs`` together."""
    with timed(profile, "compile"):
        vehicles = [vehicle(job) for job in jobs]
    return BatchSimulation(vehicles, nthread=nthread, profile=profile)


def records_of(jobs: list[Job], outcomes: list, profile: Profile | None = None) -> list[dict]:
    """The records of ``jobs`` from their batch's outcomes, in order."""
    with timed(profile, "metrics"):
        return [record(job, o.log, o.cause, o.time) for job, o in zip(jobs, outcomes)]


def run_pieces(
    items: Sequence[T],
    vehicle_of: Callable[[T], Vehicle],
    record_of: Callable[[T, Vehicle, Outcome], dict],
    piece: int,
    label: str,
    progress: bool = True,
    nthread: int = 0,
    log_rate: float | None = None,
) -> list[dict]:
    """The engine of the batched campaigns: ``items`` (the claims' runs, a sea's draws; the
    sweep streams its jobs through :func:`batch_of` and :func:`records_of` on its backends)
    run ``piece`` at a time, each piece one
    :class:`~huauv_mj.sim.batch.BatchSimulation` (so that only a piece's logs are held at
    once), a progress bar over them; each item's record from its vehicle's outcome, in
    order."""
    records: list[dict] = []
    with bar(len(items), label, progress) as shown:
        for start in range(0, len(items), piece):
            part = items[start : start + piece]
            vehicles = [vehicle_of(item) for item in part]
            outcomes = BatchSimulation(vehicles, nthread=nthread).run(log_rate=log_rate)
            records += [record_of(i, v, o) for i, v, o in zip(part, vehicles, outcomes)]
            shown.update(len(part))
    return records


def job_record(job: Job, _vehicle: Vehicle, outcome: Outcome) -> dict:
    """A job's record from its outcome (:func:`record`), for :func:`run_pieces`."""
    return record(job, outcome.log, outcome.cause, outcome.time)
