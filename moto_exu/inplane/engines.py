"""One entry point for both in-plane engines: ``simulate(bike, manoeuvre, engine=...)``."""

from __future__ import annotations

from moto_exu.inplane.drive import STANDARD_PHASES, Phase, synthetic_manoeuvre
from moto_exu.inplane.result import InplaneResult
from moto_exu.params import Motorcycle

ENGINES = ("exudyn", "handwritten")
# the standard ~30 s synthetic manoeuvre plus 5 s of steady straight: 35 s
VALIDATION_PHASES = STANDARD_PHASES + (Phase(5.0, 0.0, 0.0),)


def validation_manoeuvre(bike: Motorcycle):
    """The 35 s synthetic manoeuvre of the engine validation and benchmark: 3 s at 60 m/s,
    braking at 8 m/s^2, a steady turn at up to 0.9 rad roll, acceleration out, a straight."""
    return synthetic_manoeuvre(bike, u0=60.0, phases=VALIDATION_PHASES)


def simulate(bike: Motorcycle, manoeuvre, *, engine: str = "exudyn",
             variant: str | None = None, **options) -> InplaneResult:
    """Simulate the in-plane dynamics along ``manoeuvre`` with the chosen engine.

    engine: "exudyn" (default, :func:`moto_exu.inplane.exudyn_model.simulate_exudyn`) or
    "handwritten" (:func:`moto_exu.inplane.handwritten.simulate_handwritten`); variant: a
    Fig. 9 design variant name applied to ``bike`` first (None: the bike as given); options go
    to the engine (for example ``dt`` for Exudyn, ``rtol`` for the hand-written engine).
    """
    from moto_exu.inplane.parameters import variant as apply_variant  # noqa: PLC0415

    if engine not in ENGINES:
        raise ValueError(f"unknown in-plane engine {engine!r} (known: {', '.join(ENGINES)})")
    if variant is not None:
        bike = apply_variant(bike, variant)
    name = variant or "reference"
    if engine == "exudyn":
        from moto_exu.inplane.exudyn_model import simulate_exudyn  # noqa: PLC0415

        res = simulate_exudyn(bike, manoeuvre, **options)
    else:
        from moto_exu.inplane.handwritten import simulate_handwritten  # noqa: PLC0415

        res = simulate_handwritten(bike, manoeuvre, **options)
    res.meta["variant"] = name
    return res
