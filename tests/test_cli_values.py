"""Values a user types: a negative number after any option, bad seeds, durations and job
counts refused with exit 2 and the command's own usage line."""

from __future__ import annotations

import pytest

from huauv_mj.cli import main


def test_an_option_takes_a_value_that_starts_with_a_minus_sign(capsys):
    assert main(["run", "hover-air", "--duration", "0.2", "--current", "-0.3,0"]) == 0
    assert "hover-air" in capsys.readouterr().out


def _code(argv: list[str]) -> int:
    """The exit status: what ``main`` returns, or argparse's exit."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code)


@pytest.mark.parametrize(
    "argv, words",
    [
        (["run", "hover-air", "--sea", "-0.3,3"], ["Hs must be >= 0, got -0.3"]),
        (["run", "hover-air", "--seed", "-1"], ["--seed: must be >= 0, got '-1'"]),
        (["run", "hover-air", "--duration", "1e9"], ["100000000000 rows", "of memory"]),
        (["mission", "--jobs", "0"], ["--jobs: must be >= 1, got '0'"]),
    ],
)
def test_bad_values_exit_2_with_the_commands_usage(argv, words, capsys):
    assert _code(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: huauv {argv[0]} "), err
    for w in words:
        assert w in err, err
