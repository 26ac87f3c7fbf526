"""The figure of the rotors' surface effects against h/R, measured on the plugin with its
default coefficients: ``docs/figures/rotor_surface.png``.

Makes that figure, which docs/fluid.md shows ("Rotors at the surface").

Run: ``.venv/bin/python studies/rotor_surface.py`` (a few seconds).
"""

from __future__ import annotations

from pathlib import Path

from huauv_mj.experiments.rotor_surface import figure

if __name__ == "__main__":
    print(f"wrote {figure(Path(__file__).resolve().parents[1] / 'docs/figures/rotor_surface.png')}")
