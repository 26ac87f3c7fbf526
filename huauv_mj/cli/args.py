"""Argument types for the ``huauv`` command line: each names the bad value it refuses."""

from __future__ import annotations

import argparse

from controllers import CONTROLLERS

__all__ = ["bench_sections", "controller", "controller_list", "count", "current",
           "manoeuvre_list", "positive", "rotor_effects", "rotor_radius", "scenario", "task_list",
           "water", "waves"]  # fmt: skip

CONTROLLER_NAMES = tuple(CONTROLLERS)  # the registry in controllers/ is the one list


def controller(value: str) -> str:
    if value not in CONTROLLER_NAMES:
        raise argparse.ArgumentTypeError(
            f"unknown controller {value!r}; valid names: {', '.join(CONTROLLER_NAMES)}"
        )
    return value


def controller_list(value: str) -> list[str]:
    names = [v.strip() for v in value.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError("no controllers given")
    return [controller(n) for n in names]


def scenario(value: str) -> str:
    from huauv_mj.experiments.scenarios import SCENARIOS

    if value not in SCENARIOS:
        raise argparse.ArgumentTypeError(
            f"unknown scenario {value!r}; valid names: {', '.join(SCENARIOS)}"
        )
    return value


def manoeuvre_list(value: str) -> list[str]:
    names = [v.strip() for v in value.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError("no manoeuvres given")
    return [scenario(n) for n in names]


def task_list(value: str) -> list[str]:
    from huauv_mj.suite import SUITE

    names = [v.strip() for v in value.split(",") if v.strip()]
    for n in names:
        if n not in SUITE:
            raise argparse.ArgumentTypeError(f"unknown task {n!r}; valid names: {', '.join(SUITE)}")
    if not names:
        raise argparse.ArgumentTypeError("no tasks given")
    return names


def bench_sections(value: str) -> list[str]:
    """``huauv bench --only``: comma-separated sections of :data:`huauv_mj.bench.sections.SECTIONS`
    (each once, in the order given)."""
    from huauv_mj.bench.sections import SECTIONS

    names = list(dict.fromkeys(v.strip() for v in value.split(",") if v.strip()))
    for n in names:
        if n not in SECTIONS:
            raise argparse.ArgumentTypeError(
                f"unknown section {n!r}; valid names: {', '.join(SECTIONS)}"
            )
    if not names:
        raise argparse.ArgumentTypeError(f"no sections given; valid names: {', '.join(SECTIONS)}")
    return names


def positive(value: str) -> float:
    try:
        x = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None
    if not x > 0 or x != x or x == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {value!r}")
    return x


def count0(value: str) -> int:
    """A whole number >= 0."""
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {value!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value!r}")
    return n


def count(value: str) -> int:
    """A whole number >= 1."""
    n = count0(value)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value!r}")
    return n


def _numbers(value: str, lo: int, hi: int, what: str) -> list[float]:
    parts = [v.strip() for v in value.split(",")]
    try:
        numbers = [float(v) for v in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what}: not numbers: {value!r}") from None
    if not lo <= len(numbers) <= hi or not all(x == x and abs(x) != float("inf") for x in numbers):
        raise argparse.ArgumentTypeError(
            f"{what}: expected {lo} to {hi} finite numbers, got {value!r}"
        )
    return numbers


def waves(value: str) -> tuple[float, float, float]:
    """``HEIGHT,PERIOD[,DIRECTION]``: crest-to-trough height [m], period [s], direction of
    travel [deg from +x towards +y]."""
    numbers = _numbers(value, 2, 3, "--waves HEIGHT,PERIOD[,DIRECTION]")
    height, period, direction = (*numbers, 0.0)[:3]
    if height < 0 or period <= 0:
        raise argparse.ArgumentTypeError(
            f"--waves: height must be >= 0 and period > 0, got {value!r}"
        )
    return height, period, direction


def sea(value: str) -> tuple[float, ...]:
    """``HS,TP[,GAMMA[,DIRECTION[,SPREAD]]]``: a JONSWAP sea (:class:`~huauv_mj.core.water.Sea`):
    significant height [m], peak period [s], peakedness (3.3), mean direction of travel [deg
    from +x towards +y] (0), cos-2s spreading exponent (0: long-crested). Each range is
    checked, and a bad value named."""
    from huauv_mj.core.errors import ParameterError
    from huauv_mj.core.water import Sea

    numbers = _numbers(value, 2, 5, "--sea HS,TP[,GAMMA[,DIRECTION[,SPREAD]]]")
    hs, tp, gamma, direction, spread = (*numbers, *(3.3, 0.0, 0.0)[len(numbers) - 2 :])
    try:
        Sea(hs, tp, gamma, direction, spread)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(f"--sea {value!r}: {exc}") from exc
    return hs, tp, gamma, direction, spread


def rotor_effects(value: str) -> tuple[str, ...]:
    """``all``, ``none`` or a comma list of the plugin's rotor surface effects."""
    from huauv_mj.core.rotor_effects import ROTOR_EFFECTS

    names = [v.strip() for v in value.split(",") if v.strip()]
    if names == ["all"]:
        return ROTOR_EFFECTS
    if names == ["none"]:
        return ()
    if "all" in names or "none" in names:
        raise argparse.ArgumentTypeError(
            f"--rotor-effects: 'all' and 'none' stand alone, got {value!r}"
        )
    bad = [n for n in names if n not in ROTOR_EFFECTS]
    if bad or not names:
        raise argparse.ArgumentTypeError(
            f"--rotor-effects: unknown effect {(bad or [value])[0]!r}; "
            f"valid: all, none, {', '.join(ROTOR_EFFECTS)}"
        )
    return tuple(names)


def rotor_radius(value: str) -> tuple[float, ...]:
    """``R`` or ``R1,...,Rn``: the rotors' disc radii [m], each > 0."""
    numbers = _numbers(value, 1, 8, "--rotor-radius R[,R2,...]")
    for r in numbers:
        if not r > 0:
            raise argparse.ArgumentTypeError(f"--rotor-radius: a radius must be > 0 m, got {r:g}")
    return tuple(numbers)


def heights(value: str) -> list[float]:
    """``HS,...``: significant wave heights [m], each >= 0."""
    numbers = _numbers(value, 1, 20, "--heights HS,...")
    for h in numbers:
        if h < 0:
            raise argparse.ArgumentTypeError(f"--heights: Hs must be >= 0 m, got {h:g}")
    return numbers


def current(value: str) -> tuple[float, float, float]:
    """``VX,VY[,SHEAR]``: the surface current [m/s] and how much it weakens per metre of
    depth [1/s, along its own direction]."""
    numbers = _numbers(value, 2, 3, "--current VX,VY[,SHEAR]")
    return tuple((*numbers, 0.0)[:3])  # type: ignore[return-value]


def fluid_alias(value: str) -> str:
    """``--fluid``, an alias of ``--immersion``: "paper" is "blend", "geometric" itself."""
    aliases = {"paper": "blend", "geometric": "geometric"}
    if value not in aliases:
        raise argparse.ArgumentTypeError(
            f"invalid choice: {value!r} (choose from {', '.join(map(repr, aliases))})"
        )
    return aliases[value]


def wave_inertia(value: str) -> float:
    """``C``: the waves' inertia force's coefficient, a finite number >= 0."""
    import math

    try:
        c = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--wave-inertia: not a number: {value!r}") from None
    if not math.isfinite(c) or c < 0:
        raise argparse.ArgumentTypeError(
            f"--wave-inertia must be a finite number >= 0, got {value}"
        )
    return c


def water(
    immersion: str | None,
    wave: tuple | None,
    flow: tuple | None,
    vehicle: str = "octorotor",
    sea_: tuple | None = None,
    seed: int = 0,
    effects: tuple[str, ...] = (),
    radius: tuple[float, ...] | None = None,
    inertia: float | None = None,
):
    """The :class:`~huauv_mj.core.water.Water` of the ``--immersion``, ``--waves``, ``--sea``,
    ``--current``, ``--rotor-effects`` and ``--rotor-radius`` options (``immersion`` None: the
    vehicle's own; the sea's phases and directions from ``seed``). None where none is given:
    the vehicle's own still water."""
    import math

    from huauv_mj.core.errors import ParameterError
    from huauv_mj.core.rotor_effects import RotorEffects
    from huauv_mj.core.vehicles import params_for
    from huauv_mj.core.water import Sea, Water, Wave

    given = (immersion, wave, flow, sea_, radius, inertia)
    if all(g is None for g in given) and not effects:
        return None
    if radius is not None and not effects:
        raise ParameterError("--rotor-radius is given, but no --rotor-effects")
    if wave is not None and sea_ is not None:
        raise ParameterError("give --waves or --sea, not both")
    if immersion is None:
        immersion = params_for(vehicle).water.immersion
    if inertia is not None and immersion != "geometric":
        raise ParameterError("--wave-inertia applies to --immersion geometric")
    waves_: tuple = ()
    if wave is not None and wave[0] > 0:
        waves_ = (Wave(wave[0] / 2, wave[1], math.radians(wave[2])),)
    if sea_ is not None and sea_[0] > 0:
        hs, tp, gamma, direction, spread = sea_
        waves_ = Sea(hs, tp, gamma, math.radians(direction), spread, seed=seed).waves()
    vel = shear = (0.0, 0.0, 0.0)
    if flow is not None:
        vx, vy, rate = flow
        speed = math.hypot(vx, vy)
        vel = (vx, vy, 0.0)
        shear = (rate * vx / speed, rate * vy / speed, 0.0) if speed > 0 else (0.0, 0.0, 0.0)
    rotors = RotorEffects(effects=effects, radius=radius)
    return Water(
        immersion=immersion, waves=waves_, current=vel, current_shear=shear,
        rotor_effects=rotors, wave_inertia=1.0 if inertia is None else inertia,
    )  # fmt: skip


def water_of(args: argparse.Namespace):
    """:func:`water` from a command's parsed ``--immersion``, ``--waves``, ``--current``,
    ``--vehicle``, ``--sea``, ``--rotor-effects``, ``--rotor-radius``, ``--wave-inertia`` and
    ``--seed`` (0 where the command has none)."""
    seed = getattr(args, "seed", 0)
    return water(args.immersion, args.waves, args.current, args.vehicle, args.sea, seed,
                 args.rotor_effects, args.rotor_radius, args.wave_inertia)  # fmt: skip
