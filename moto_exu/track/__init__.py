"""Tracks: curvature, widths (and for 3D roads slope and bank) over arc length, file formats,
shipped tracks, builder."""

from moto_exu.track.build import Arc, Clothoid, Straight, build_strip
from moto_exu.track.formats import (
    load_track,
    read_fastest_lap_xml,
    read_native,
    read_tumftm_csv,
    shipped_names,
    write_native,
    write_tumftm_csv,
)
from moto_exu.track.geometry import Track, TrackError, from_centreline

__all__ = [
    "Arc", "Clothoid", "Straight", "Track", "TrackError", "build_strip",
    "from_centreline", "load_track", "read_fastest_lap_xml", "read_native", "read_tumftm_csv",
    "shipped_names", "write_native", "write_tumftm_csv",
]
