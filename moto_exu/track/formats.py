"""Track files: TUMFTM racetrack-database CSV, fastest-lap XML and the native ``.track``.

``load_track`` dispatches on the suffix, or resolves a shipped name from the data package
``moto_exu.tracks_data``. Every reader raises :class:`TrackError` naming the file, the
field and, where there is one, the line. The native writer is ``Track.to_native`` (in
geometry.py, so that the geometry imports no file format); ``write_native`` here calls it.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path
from xml.parsers import expat

import numpy as np

from moto_exu.track.geometry import (
    ANGLE_TOL_RAD,
    NATIVE_COLUMNS,
    ROAD_COLUMNS,
    Track,
    TrackError,
    from_centreline,
    validate_nodes,
    validate_road,
)

TUMFTM_COLUMNS = ("x_m", "y_m", "w_tr_right_m", "w_tr_left_m")
NATIVE_KEYS = ("name", "closed", "x0_m", "y0_m", "psi0_rad")
NATIVE_3D_KEYS = ("dimensions", "z0_m")  # optional: dimensions 2 (default) or 3
SUFFIXES = (".track", ".xml", ".csv")


def _error(path, field, msg, line=None) -> TrackError:
    where = f"{path}: field '{field}'" + (f", line {line}" if line is not None else "")
    return TrackError(f"{where}: {msg}")


def _number(text: str, path, field, line) -> float:
    try:
        return float(text)
    except ValueError:
        raise _error(path, field, f"cannot parse number {text.strip()!r}", line) from None


def _read_table(path: Path, columns, header_prefix_ok: bool, optional=()):
    """Comment lines, column header and rows of a commented CSV: (comments, data, lines).

    The header is the first line naming ``columns[0]`` (it may start with '#' if
    header_prefix_ok); ``data`` maps each wanted column, and each ``optional`` column the
    header names, to a float array.
    """
    text = _read_text(path)
    comments, header, rows, lines = [], None, [], []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        body = line.lstrip("#").strip()
        is_header = header is None and columns[0] in [c.strip() for c in body.split(",")]
        if is_header and (header_prefix_ok or not line.startswith("#")):
            header = [c.strip() for c in body.split(",")]
            continue
        if line.startswith("#"):
            comments.append((n, body))
            continue
        if header is None:
            raise _error(path, "header", f"expected a header naming {', '.join(columns)}", n)
        fields = [f.strip() for f in line.split(",")]
        if len(fields) != len(header):
            raise _error(path, "row", f"{len(fields)} values for {len(header)} columns", n)
        rows.append(fields)
        lines.append(n)
    if header is None:
        raise _error(path, "header", f"no header naming {', '.join(columns)}")
    for c in columns:
        if c not in header:
            raise _error(path, c, f"missing column (header has {', '.join(header)})")
    if not rows:
        raise _error(path, "rows", f"no data rows after the header ({', '.join(header)})")
    wanted = list(columns) + [c for c in optional if c in header]
    data = {c: np.array([_number(r[header.index(c)], path, c, n) for r, n in zip(rows, lines,
                                                                                  strict=True)])
            for c in wanted}
    return comments, data, np.array(lines)


def _read_text(path: Path) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TrackError(f"{path}: file not found") from None
    except UnicodeDecodeError as exc:
        raise TrackError(f"{path}: not a UTF-8 text file ({exc})") from None


def _check_nan(path, data: dict, lines) -> None:
    for field, arr in data.items():
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise _error(path, field, "value is NaN or infinite", int(lines[bad[0]]))


def read_tumftm_csv(path, *, closed: bool = True, name: str | None = None) -> Track:
    """Read a TUMFTM racetrack-database CSV (x_m, y_m, w_tr_right_m, w_tr_left_m; m).

    Closed by default (the database's convention); pass closed=False for an open strip.
    """
    path = Path(path)
    comments, d, lines = _read_table(path, TUMFTM_COLUMNS, header_prefix_ok=True)
    _check_nan(path, d, lines)
    source = "\n".join(c for _, c in comments) or f"TUMFTM CSV {path.name}"
    return from_centreline(d["x_m"], d["y_m"], d["w_tr_left_m"], d["w_tr_right_m"],
                           closed=closed, name=name or path.stem, source=source,
                           where=str(path), lines=lines,
                           fields=("x_m,y_m", "curvature", "w_tr_left_m", "w_tr_right_m"))


def write_tumftm_csv(track: Track, path, ds: float | None = None) -> None:
    """Write the centreline and widths as a TUMFTM CSV, sampled at the nodes or every ds m."""
    s = track.s_nodes if ds is None else track.resampled(ds).s_nodes
    if track.closed:
        s = s[:-1]  # the database repeats no point: the last row connects to the first
    x, y = track.position(s)
    rows = np.column_stack([x, y, track.width_right(s), track.width_left(s)])
    head = "".join(f"# {line}\n" for line in track.source.splitlines())
    head += f"# track '{track.name}', {'closed' if track.closed else 'open'}, written by moto_exu\n"
    body = "".join(f"{a:.4f},{b:.4f},{c:.4f},{e:.4f}\n" for a, b, c, e in rows)
    Path(path).write_text(head + "# " + ",".join(TUMFTM_COLUMNS) + "\n" + body, encoding="utf-8")


def read_native(path) -> Track:
    """Read a native ``.track`` file, 2D or 3D (see docs/tracks.md)."""
    path = Path(path)
    comments, d, lines = _read_table(path, NATIVE_COLUMNS, header_prefix_ok=False,
                                     optional=ROAD_COLUMNS)
    keys, source = {}, []
    for n, body in comments:
        key, sep, value = body.partition(":")
        key = key.strip()
        if sep and key == "source":
            source.append(value.strip())
        elif sep and key in NATIVE_KEYS + NATIVE_3D_KEYS:
            keys[key] = (value.strip(), n)
    for key in NATIVE_KEYS:
        if key not in keys:
            raise _error(path, key, f"missing header line '# {key}: ...'")
    closed_text, n = keys["closed"]
    if closed_text.lower() not in ("true", "false"):
        raise _error(path, "closed", f"expected true or false, got {closed_text!r}", n)
    closed = closed_text.lower() == "true"
    pose = [_number(keys[k][0], path, k, keys[k][1]) for k in ("x0_m", "y0_m", "psi0_rad")]
    road = _native_road(path, keys, d, lines)
    _check_nan(path, d, lines)
    s, k, wl, wr = (d[c] for c in NATIVE_COLUMNS)
    repeated = NATIVE_COLUMNS[1:] + (tuple(c for c in ROAD_COLUMNS if c in d) if road else ())
    for c in repeated if closed and s.size else ():
        if abs(d[c][-1] - d[c][0]) > 1e-9:
            raise _error(path, c, "closed track: last row must repeat the first row's "
                         "curvature, widths (and angles, rates)", int(lines[-1]))
    if s.size and abs(s[0]) > 1e-9:
        raise _error(path, "s_m", f"arc length must start at 0, got {s[0]}", int(lines[0]))
    validate_nodes(s, k, wl, wr, where=str(path), lines=lines, min_points=4,
                   fields=NATIVE_COLUMNS)
    return Track(s, k, wl, wr, x0=pose[0], y0=pose[1], psi0=pose[2], closed=closed,
                 name=keys["name"][0], source="\n".join(source), where=str(path), lines=lines,
                 fields=NATIVE_COLUMNS, road_fields=ROAD_COLUMNS, **road)


def _native_road(path, keys, d, lines) -> dict:
    """Track keywords of a 3D native file (slope, bank, optional rates, z0); {} for 2D."""
    dims_text, n = keys.get("dimensions", ("2", None))
    if dims_text not in ("2", "3"):
        raise _error(path, "dimensions", f"expected 2 or 3, got {dims_text!r}", n)
    given = [c for c in ROAD_COLUMNS if c in d]
    if dims_text == "2":
        if given:
            raise _error(path, given[0], "3D column in a file without '# dimensions: 3'")
        return {}
    for c in ROAD_COLUMNS[:2]:
        if c not in d:
            raise _error(path, c, "missing column (required by '# dimensions: 3')")
    z0 = _number(keys["z0_m"][0], path, "z0_m", keys["z0_m"][1]) if "z0_m" in keys else 0.0
    names = ("slope", "bank", "slope_rate", "bank_rate")
    return {"z0": z0, **{k: d[c] for k, c in zip(names, ROAD_COLUMNS, strict=True) if c in d}}


def write_native(track: Track, path) -> None:
    """Write a native ``.track`` file (the same as ``track.to_native(path)``)."""
    track.to_native(path)


def _parse_xml(path: Path):
    """Element texts, attributes and start lines by slash path ('data/centerline/x')."""
    elements, stack = {}, []
    parser = expat.ParserCreate()

    def start(tag, attrs):
        stack.append(tag)
        elements["/".join(stack)] = {"text": [], "attrs": attrs, "line": parser.CurrentLineNumber}

    def end(tag):
        stack.pop()

    def chars(data):
        elements["/".join(stack)]["text"].append(data)

    parser.StartElementHandler, parser.EndElementHandler = start, end
    parser.CharacterDataHandler = chars
    try:
        parser.Parse(_read_text(path), True)
    except expat.ExpatError as exc:
        raise _error(path, "xml", f"malformed XML ({expat.errors.messages[exc.code]})",
                     exc.lineno) from None
    return elements


def _xml_array(elements, path, field):
    key = "circuit/data/" + field
    if key not in elements:
        raise _error(path, field, "missing element under <data>")
    el = elements[key]
    parts = "".join(el["text"]).split(",")
    values = np.array([_number(p, path, field, el["line"]) for p in parts])
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise _error(path, field, f"value {bad[0]} is NaN or infinite", el["line"])
    return values, el["line"]


def _left_fraction(x, y, bx, by) -> float:
    """Fraction of border points (bx, by) lying left of the centreline polyline (x, y)."""
    tx, ty = np.gradient(x), np.gradient(y)
    return float(np.mean(tx * (by - y) - ty * (bx - x) > 0.0))


XML_2D_FIELDS = ("arclength", "centerline/x", "centerline/y", "left_boundary/x",
                 "left_boundary/y", "right_boundary/x", "right_boundary/y", "nl", "nr")
XML_3D_FIELDS = ("centerline/z", "left_boundary/z", "right_boundary/z", "pitch", "roll",
                 "pitch_dot", "roll_dot")
# m: largest disagreement between a 3D file's elevation and the trapezoidal integral of the
# sine of its slope (fastest-lap integrates so: its Mugello agrees to 1e-12 m)
ELEVATION_TOL_M = 0.1


def read_fastest_lap_xml(path, *, name: str | None = None) -> Track:
    """Read a fastest-lap circuit XML (its y points south; converted to y north).

    The physically left border is checked from the boundary points, not trusted from tags.
    ``<circuit dimensions="3">`` with non-zero z, pitch or roll gives a 3D track (file frame
    x east, y south, z down: elevation = -z, slope = pitch, bank = roll; docs/tracks.md);
    a file whose z, pitch and roll are all zero (fastest-lap's mugello_2d.xml also says
    dimensions="3") is read as 2D.
    """
    path = Path(path)
    el = _parse_xml(path)
    if "circuit" not in el:
        raise _error(path, "circuit", "root element <circuit> missing")
    attrs, root_line = el["circuit"]["attrs"], el["circuit"]["line"]
    kind = attrs.get("type", "")
    if kind not in ("closed", "open"):
        raise _error(path, "type", f"circuit type must be 'closed' or 'open', got {kind!r}",
                     root_line)
    dims = attrs.get("dimensions", "2")
    if dims not in ("2", "3"):
        raise _error(path, "dimensions", f"must be 2 or 3, got {dims!r}", root_line)
    fields = XML_2D_FIELDS + (XML_3D_FIELDS if dims == "3" else ())
    arr = {f: _xml_array(el, path, f) for f in fields}
    n = arr["arclength"][0].size
    for f, (values, line) in arr.items():
        if values.size != n:
            raise _error(path, f, f"{values.size} values, arclength has {n}", line)
    s, line = arr["arclength"]
    bad = np.flatnonzero(np.diff(s) <= 0.0)
    if bad.size:
        raise _error(path, "arclength", f"not increasing at point {bad[0] + 1}", line)
    x, y = arr["centerline/x"][0], -arr["centerline/y"][0]
    left = _physical_left(path, arr, x, y)
    lines = np.full(n, arr["centerline/x"][1])
    is_3d = dims == "3" and any(np.any(arr[f][0] != 0.0)
                                for f in ("centerline/z", "pitch", "roll"))
    source = (f"fastest-lap XML {path.name} (MIT, (c) 2021 Juan Manzanero); {left['note']}; "
              f"file track_length {_file_length(arr, is_3d):.3f} m")
    road = _xml_road(path, arr, left) if is_3d else {}
    return from_centreline(x, y, left["nl"], left["nr"], closed=kind == "closed",
                           name=name or path.stem, source=source, where=str(path),
                           lines=lines, fields=left["fields"], **road)


def _file_length(arr, is_3d: bool) -> float:
    """The file's arclength at its last point plus the chord back to the first (m)."""
    cols = ("x", "y", "z") if is_3d else ("x", "y")
    ends = [arr[f"centerline/{c}"][0][[0, -1]] for c in cols]
    return float(arr["arclength"][0][-1] + np.sqrt(sum((e[1] - e[0]) ** 2 for e in ends)))


def _physical_left(path, arr, x, y) -> dict:
    """Which tagged border is on the physical left (y flipped to north): the widths and
    the borders' z in physical order, the field names and a provenance note."""
    lx, ly = arr["left_boundary/x"][0], -arr["left_boundary/y"][0]
    rx, ry = arr["right_boundary/x"][0], -arr["right_boundary/y"][0]
    f_left, f_right = _left_fraction(x, y, lx, ly), _left_fraction(x, y, rx, ry)
    tags = ["left", "right"]
    if f_left > 0.9 and f_right < 0.1:
        note = "left_boundary verified on the physical left (y flipped to north)"
    elif f_left < 0.1 and f_right > 0.9:
        tags = ["right", "left"]
        note = "tags left/right swapped to match the physical sides (y flipped to north)"
    else:
        raise _error(path, "left_boundary", "cannot tell which border is on the left",
                     arr["left_boundary/x"][1])
    nl, nr = (arr["n" + t[0]][0] for t in tags)
    out = {"nl": nl, "nr": nr, "note": note, "fields": ("centerline", "curvature",
                                                        "n" + tags[0][0], "n" + tags[1][0])}
    if "left_boundary/z" in arr:
        out["z_borders"] = tuple(arr[f"{t}_boundary/z"] for t in tags)
    return out


def _xml_road(path, arr, left) -> dict:
    """Elevation (m, up) and bank of a 3D file, after its consistency checks: from_centreline
    keywords. File frame x east, y south, z down: slope = pitch, bank = roll."""
    s = arr["arclength"][0]
    z = -arr["centerline/z"][0]
    pitch, roll = arr["pitch"][0], arr["roll"][0]
    fields = ("pitch", "roll", "pitch_dot", "roll_dot")
    validate_road(s, pitch, roll, arr["pitch_dot"][0], arr["roll_dot"][0], where=str(path),
                  fields=fields, lines={f: arr[f][1] for f in fields})
    z_int = z[0] + np.concatenate(([0.0], np.cumsum(0.5 * np.diff(s) * (
        np.sin(pitch[1:]) + np.sin(pitch[:-1])))))
    miss = np.abs(z - z_int)
    if miss.max() > ELEVATION_TOL_M:
        i = int(np.argmax(miss))
        raise _error(path, "centerline/z", f"elevation -z differs from the integrated sine "
                     f"of pitch by {miss[i]:.3f} m at s = {s[i]:.3f} m (tolerance "
                     f"{ELEVATION_TOL_M:g} m)", arr["centerline/z"][1])
    _check_borders(path, arr, left, z, pitch, roll)
    return {"z": z, "bank": (s, roll, arr["roll_dot"][0])}


def _check_borders(path, arr, left, z, pitch, roll) -> None:
    """Raise unless the borders' height difference matches the bank: (z_left - z_right) /
    (nl + nr) = cos(pitch) sin(roll), within sin(ANGLE_TOL_RAD)."""
    zl, zr = (-b[0] for b in left["z_borders"])
    rise = (zl - zr) / (left["nl"] + left["nr"]) - np.cos(pitch) * np.sin(roll)
    i = int(np.argmax(np.abs(rise)))
    if abs(rise[i]) > np.sin(ANGLE_TOL_RAD):
        raise _error(path, "roll", f"disagrees with the borders' elevations at point {i}: "
                     f"(z_left - z_right)/width differs from cos(pitch) sin(roll) by "
                     f"{rise[i]:.2e} (tolerance sin({ANGLE_TOL_RAD:g} rad))", arr["roll"][1])


def shipped_names() -> list[str]:
    """Names of the tracks shipped in moto_exu.tracks_data."""
    root = importlib.resources.files("moto_exu.tracks_data")
    return sorted({Path(p.name).stem for p in root.iterdir() if p.name.endswith(SUFFIXES)})


def _load_path(path: Path, **options) -> Track:
    readers = {".csv": read_tumftm_csv, ".xml": read_fastest_lap_xml, ".track": read_native}
    reader = readers.get(path.suffix.lower())
    if reader is None:
        raise TrackError(f"{path}: unknown track format suffix {path.suffix!r} "
                         f"(expected one of {', '.join(SUFFIXES)})")
    if not path.is_file():
        raise TrackError(f"{path}: file not found")
    return reader(path, **options)


def load_track(name_or_path, **options) -> Track:
    """Load a track from a path (.csv, .xml, .track) or a shipped name ('mugello_t1_t3').

    options go to the reader (e.g. closed=False for a TUMFTM CSV).
    """
    text = str(name_or_path)
    if Path(text).suffix or "/" in text or "\\" in text:
        return _load_path(Path(text), **options)
    root = importlib.resources.files("moto_exu.tracks_data")
    for suffix in SUFFIXES:
        res = root / f"{text}{suffix}"
        if res.is_file():
            with importlib.resources.as_file(res) as real:
                track = _load_path(Path(real), **options)
            track.name = text
            return track
    raise TrackError(f"shipped track {text!r} not found; available: "
                     f"{', '.join(shipped_names()) or '(none)'}")
