import os

os.environ.setdefault("MUJOCO_GL", "osmesa")

import mujoco  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture
def compile_error():
    """``compile_error(xml, config)``: the message of the ValueError that compiling ``xml``
    with its body "hull" attached to the fluid under ``config`` raises (it must raise)."""

    def error(xml: str, config: dict[str, str]) -> str:
        from huauv_mj import hydro

        hydro.load_plugin()
        spec = mujoco.MjSpec.from_string(xml)
        hydro.attach(spec, "hull")
        spec.plugins[0].config = config
        with pytest.raises(ValueError) as err:
            spec.compile()
        return str(err.value)

    return error
