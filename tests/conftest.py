"""Session-wide test settings and shared solves: compiled problem functions go to a
temporary cache; the main job's Table 2 sweep (with its reference lap) is solved once; the
reference motorcycle's multibody engine is built once per test module."""

import dataclasses
import os

import pytest


@pytest.fixture(scope="session", autouse=True)
def codegen_cache(tmp_path_factory):
    """Keep the tests hermetic: MOTO_EXU_CACHE in a session temporary folder."""
    old = os.environ.get("MOTO_EXU_CACHE")
    os.environ["MOTO_EXU_CACHE"] = str(tmp_path_factory.mktemp("moto_exu_cache"))
    yield os.environ["MOTO_EXU_CACHE"]
    if old is None:
        os.environ.pop("MOTO_EXU_CACHE", None)
    else:
        os.environ["MOTO_EXU_CACHE"] = old


@pytest.fixture(scope="session")
def table2_sweep(tmp_path_factory):
    """The shipped Table 2 sweep as the main job runs it, without its sensitivity solves: the
    reference lap (cold) and the eight variations (warm), written to result files."""
    from moto_exu.sweep import load_spec, run_sweep

    spec = dataclasses.replace(load_spec("table2"), sensitivity=None)
    return run_sweep(spec, tmp_path_factory.mktemp("table2"), progress=False)


@pytest.fixture(scope="session")
def reference_lap(table2_sweep):
    """The main job's reference manoeuvre, read back from the sweep's result files."""
    from moto_exu.manoeuvre.result import ManoeuvreResult
    from moto_exu.sweep.records import case_dir

    return ManoeuvreResult.load(case_dir(table2_sweep.out_dir, "reference"))


@pytest.fixture
def terminal_sigint():
    """This process's SIGINT as a Python started from a terminal has it (a test run as a
    background job of a non-interactive shell, as CI may be, inherits it ignored)."""
    import signal

    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


@pytest.fixture(scope="module")
def aprilia():
    """The reference motorcycle on elastic tyres, with aerodynamics and the chain, built with
    the steer and drive inputs: (model, Equations, its speed law)."""
    from moto_exu.multibody.engine import build
    from moto_exu.multibody.equations import Equations
    from moto_exu.multibody.motorcycle import motorcycle_layout
    from moto_exu.multibody.speed_law import SpeedLaw
    from moto_exu.params.motorcycle import load_bike

    bike = load_bike("aprilia_250_1998")
    model = build(motorcycle_layout(bike), steer_input=True, drive_input=True)
    law = SpeedLaw.of(model.layout, bike.inplane.ctrl_kp, bike.inplane.ctrl_kd,
                      rear_grip=bike.inplane.ctrl_rear_grip)
    return model, Equations(model), law
