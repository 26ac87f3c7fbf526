"""A model that declares ``huauv.fluid`` itself, as ``huauv fluid-check`` takes it: the
instance it declares, and each run's terms from the model's own."""

from __future__ import annotations

import mujoco

from huauv_mj.physics import hydro

__all__ = ["TERMS", "declared", "term_set", "terms"]

TERMS = ("buoyancy", "linear_drag", "angular_drag", "added_mass", "gyroscopic", "medium",
         "disturbance", "radiation")  # the plugin's (hydro_config.c; a test compares)  # fmt: skip


def term_set(terms: str) -> set[str]:
    out: set[str] = set()
    for i, t in enumerate(terms.replace(",", " ").split()):
        if t == "all":
            out |= set(TERMS)
        elif t.startswith("-"):
            out = (set(TERMS) if i == 0 else out) - {t[1:]}
        elif t != "none":
            out.add(t)
    return out


def terms(check: str, own: str) -> str:
    """The check's ``terms`` on a model that declares its own: those of its own among them,
    and for ``all`` its own less the matched disturbance (no force of the water's)."""
    mine = term_set(own)
    want = mine - {"disturbance"} if check == "all" else term_set(check) & mine
    return " ".join(t for t in TERMS if t in want) or "none"


def declared(spec: mujoco.MjSpec, bodies: list) -> tuple[dict, list[str]] | None:
    """The attributes of the ``huauv.fluid`` instance the model declares on ``bodies`` (the
    checked subtree), and the bodies that use it; None if it declares none there."""
    ours = {p.name: p for p in spec.plugins if p.plugin_name == hydro.PLUGIN}
    using = [b for b in bodies if b.plugin is not None and b.plugin.name in ours]
    if not using:
        return None
    plugin = ours[using[0].plugin.name]
    return dict(plugin.config), [b.name for b in using if b.plugin.name == plugin.name]
