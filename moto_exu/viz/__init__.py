"""Visualisation: Rerun recordings (``recording``) and the paper's figures (``figures``).

Both read results (ManoeuvreResult, InplaneResult, Track); neither calls a solver.
"""

from moto_exu.viz.figures import (
    SavedFigures,
    plot_engine_comparison,
    plot_inplane,
    plot_manoeuvre,
    plot_road_comparison,
    plot_telemetry,
)
from moto_exu.viz.recording import record_inplane, record_manoeuvre

__all__ = ["SavedFigures", "plot_engine_comparison", "plot_inplane", "plot_manoeuvre",
           "plot_road_comparison", "plot_telemetry", "record_inplane", "record_manoeuvre"]
