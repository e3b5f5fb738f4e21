"""moto_exu: race-motorcycle performance studies after Cossalter, Da Lio, Lot and Fabbri (1999).

The public API a script reads like the paper::

    bike = load_bike("aprilia_250_1998")
    track = load_track("simple_circuit")
    result = solve_manoeuvre(track, bike, ManoeuvreSettings(mode="lap"))
    suspension = simulate_inplane(bike, result, engine="exudyn", variant="anti-dive")
    ride = ride_multibody(bike, result, track)   # the full motorcycle with a virtual rider
    modes = root_locus("meijaard_2007", speeds=[4.0, 5.0, 6.0])   # from the Exudyn model
    aprilia = root_locus("aprilia_250_1998", speeds=[10.0, 40.0])  # the motorcycle file
"""

import importlib

from moto_exu._version import __version__

# the API's classes and loaders, imported on first use (the command line installs its
# interrupt handling before CasADi and Exudyn load; PEP 562)
_LAZY = {
    "ManoeuvreSettings": "moto_exu.manoeuvre.problem",
    "speed_profile": "moto_exu.manoeuvre.qss",
    "ManoeuvreResult": "moto_exu.manoeuvre.result",
    "ManoeuvreProblem": "moto_exu.manoeuvre.solver",
    "SolveError": "moto_exu.manoeuvre.solver",
    "solve_manoeuvre": "moto_exu.manoeuvre.solver",
    "Vehicle": "moto_exu.multibody.vehicle",
    "load_vehicle": "moto_exu.multibody.vehicle",
    "Motorcycle": "moto_exu.params.motorcycle",
    "ParameterError": "moto_exu.params.motorcycle",
    "load_bike": "moto_exu.params.motorcycle",
    "Track": "moto_exu.track",
    "TrackError": "moto_exu.track",
    "load_track": "moto_exu.track",
}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'moto_exu' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


def simulate_inplane(bike, manoeuvre, *, engine="exudyn", variant=None, **options):
    """In-plane suspension analysis along a manoeuvre (see moto_exu.inplane.engines)."""
    from moto_exu.inplane.engines import simulate

    return simulate(bike, manoeuvre, engine=engine, variant=variant, **options)


def ride_multibody(bike, manoeuvre, track=None, *, t_end=None, progress=None):
    """The full multibody model of ``bike`` (its [multibody] section) rides ``manoeuvre``
    with the virtual rider designed for it: a RideResult (steering torque, steering joint's
    angle, strokes, loads; docs/channels.md), or RideFailure (capsize, off the road) with the
    time, place and roll (see moto_exu.multibody.follow). A periodic lap is ridden once around
    from its sample nearest a steady turn (``follow.as_ridden(manoeuvre)`` is the manoeuvre
    as ridden, on the ride's arc length)."""
    from moto_exu.multibody.follow import ride_manoeuvre

    return ride_manoeuvre(manoeuvre, bike, track, t_end=t_end, progress=progress)


def root_locus(vehicle, speeds, *, roll=0.0, progress=None):
    """Modes of a multibody vehicle at each speed (m/s), straight running or in steady turns
    at ``roll`` (rad), from its Exudyn model (see moto_exu.multibody.stability). ``vehicle``: a
    Vehicle, a Motorcycle with [multibody], a Layout, a shipped vehicle or motorcycle name, or
    a vehicle or motorcycle file (moto_exu.multibody.motorcycle.multibody_layout)."""
    from moto_exu.multibody.motorcycle import multibody_layout
    from moto_exu.multibody.stability import root_locus as locus

    return locus(multibody_layout(vehicle), speeds, progress=progress, roll=roll)


__all__ = [
    "ManoeuvreProblem", "ManoeuvreResult", "ManoeuvreSettings", "Motorcycle", "ParameterError",
    "SolveError", "Track", "TrackError", "Vehicle", "load_bike", "load_track", "load_vehicle",
    "ride_multibody", "root_locus", "simulate_inplane", "solve_manoeuvre", "speed_profile",
    "__version__",
]
