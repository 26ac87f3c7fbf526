import os

os.environ.setdefault("MUJOCO_GL", "osmesa")

# first: under OSMesa it loads triton's library before mujoco loads OSMesa's LLVM
import huauv_mj  # noqa: E402, F401

# isort: split
import mujoco  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture
def compile_error():
    """``compile_error(xml, config)``: the message of the ValueError that compiling ``xml``
    with its body "hull" attached to the fluid under ``config`` raises (it must raise, with
    the plugin's message once: :func:`huauv_mj.physics.hydro.compile_spec`)."""

    def error(xml: str, config: dict[str, str]) -> str:
        from huauv_mj.physics import hydro

        hydro.load_plugin()
        spec = mujoco.MjSpec.from_string(xml)
        hydro.attach(spec, "hull")
        spec.plugins[0].config = config
        with pytest.raises(ValueError) as err:
            hydro.compile_spec(spec)
        message = str(err.value)
        assert message.count("huauv.fluid:") == 1, message
        return message

    return error


def requires(ok: bool, why: str) -> pytest.MarkDecorator:
    """Skip a test whose compiled path is unavailable (``why``); under CI (``CI=true``) fail
    it instead, so that a missing compiler or numba cannot pass as a green run."""
    return pytest.mark.huauv_requires(ok=ok, why=why)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "huauv_requires(ok, why): see conftest.requires")


def pytest_runtest_setup(item: pytest.Item) -> None:
    for mark in item.iter_markers("huauv_requires"):
        if not mark.kwargs["ok"]:
            if os.environ.get("CI", "").lower() == "true":
                pytest.fail(f"required under CI: {mark.kwargs['why']}", pytrace=False)
            pytest.skip(mark.kwargs["why"])
