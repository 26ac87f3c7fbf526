"""Argument types for the ``huauv`` command line: each names the bad value it refuses."""

from __future__ import annotations

import argparse

from controllers import CONTROLLERS

__all__ = ["controller", "controller_list", "count", "manoeuvre_list", "positive", "scenario",
           "task_list"]  # fmt: skip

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
    from huauv_mj.scenarios import SCENARIOS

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


def positive(value: str) -> float:
    try:
        x = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None
    if not x > 0 or x != x or x == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {value!r}")
    return x


def count(value: str) -> int:
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {value!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value!r}")
    return n
