"""Every bad input raises TrackError naming the file, the field and (where known) the line."""

from __future__ import annotations

import numpy as np
import pytest
from track_files import expect, write

from moto_exu.track import TrackError, load_track

CSV_HEAD = "# comment line\n# x_m,y_m,w_tr_right_m,w_tr_left_m\n"  # data starts on line 3


def circle_rows(n=40, R=60.0, w="5.0"):
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return [f"{R * np.cos(t):.4f},{R * np.sin(t):.4f},{w},{w}" for t in a]


def native_text(rows, closed="false", drop=None):
    head = {"name": "bad", "closed": closed, "x0_m": "0", "y0_m": "0", "psi0_rad": "0"}
    lines = [f"# {k}: {v}" for k, v in head.items() if k != drop]  # lines 1..5
    return "\n".join(lines + ["s_m,kappa_1pm,w_left_m,w_right_m"] + rows) + "\n"


def native_rows(n=6, kappa="0.01", w="5"):
    return [f"{10.0 * i},{kappa},{w},{w}" for i in range(n)]  # first row on line 7


def test_track_error_is_a_value_error():
    assert issubclass(TrackError, ValueError)


def test_csv_missing_column(tmp_path):
    rows = [r.rsplit(",", 1)[0] for r in circle_rows()]
    p = write(tmp_path, "m.csv", "# x_m,y_m,w_tr_right_m\n" + "\n".join(rows))
    expect(p, "w_tr_left_m", "missing column")


def test_csv_row_missing_value(tmp_path):
    rows = circle_rows()
    rows[4] = "1.0,2.0,5.0"
    expect(write(tmp_path, "r.csv", CSV_HEAD + "\n".join(rows)), "line 7")


@pytest.mark.parametrize("bad", ["nan", "NaN", "inf"])
def test_csv_nan(tmp_path, bad):
    rows = circle_rows()
    x, _, wr, wl = rows[6].split(",")
    rows[6] = ",".join([x, bad, wr, wl])
    expect(write(tmp_path, "n.csv", CSV_HEAD + "\n".join(rows)), "'y_m'", "line 9", "NaN")


def test_csv_unparsable_number(tmp_path):
    rows = circle_rows()
    rows[0] = "1.0,2.0,abc,5.0"
    expect(write(tmp_path, "u.csv", CSV_HEAD + "\n".join(rows)), "w_tr_right_m", "line 3",
           "'abc'")


def test_csv_fewer_than_4_points(tmp_path):
    expect(write(tmp_path, "f.csv", CSV_HEAD + "\n".join(circle_rows(n=3))), "at least 4")


def test_csv_non_positive_width(tmp_path):
    rows = circle_rows()
    rows[10] = ",".join(rows[10].split(",")[:3] + ["0.0"])
    expect(write(tmp_path, "w.csv", CSV_HEAD + "\n".join(rows)), "'w_tr_left_m'", "line 13")


def test_csv_repeated_point_is_non_increasing_arc_length(tmp_path):
    rows = circle_rows()
    rows[7] = rows[6]
    expect(write(tmp_path, "d.csv", CSV_HEAD + "\n".join(rows)), "not increasing", "line 10")


def test_csv_border_crosses_inside_left_turn(tmp_path):
    # counter-clockwise circle of radius 20 m: a left turn; 25 m to the left crosses
    rows = circle_rows(R=20.0, w="25.0")
    expect(write(tmp_path, "x.csv", CSV_HEAD + "\n".join(rows)), "'w_tr_left_m'", "line 3",
           "normals cross")


def test_native_non_increasing_arc_length(tmp_path):
    rows = native_rows()
    rows[3] = "15.0,0.01,5,5"
    rows[4] = "15.0,0.01,5,5"
    expect(write(tmp_path, "s.track", native_text(rows)), "'s_m'", "line 10", "not increasing")


def test_native_non_positive_width(tmp_path):
    rows = native_rows()
    rows[2] = "20.0,0.01,5,-1"
    expect(write(tmp_path, "w.track", native_text(rows)), "'w_right_m'", "line 9", "> 0")


def test_native_border_crosses_inside_right_turn(tmp_path):
    rows = native_rows(kappa="-0.05", w="21")  # radius 20 m right-hander, 21 m to the right
    expect(write(tmp_path, "c.track", native_text(rows)), "'w_right_m'", "line 7",
           "normals cross")


def test_native_left_width_at_left_turn_radius(tmp_path):
    rows = native_rows(kappa="0.05", w="20")  # width exactly the radius: still crossing
    expect(write(tmp_path, "l.track", native_text(rows)), "'w_left_m'", "normals cross")


def test_native_unparsable_number_and_nan(tmp_path):
    rows = native_rows()
    rows[1] = "10.0,0.0x1,5,5"
    expect(write(tmp_path, "u.track", native_text(rows)), "kappa_1pm", "line 8")
    rows[1] = "10.0,nan,5,5"
    expect(write(tmp_path, "n.track", native_text(rows)), "kappa_1pm", "line 8", "NaN")


def test_native_missing_header_key_and_bad_closed(tmp_path):
    expect(write(tmp_path, "k.track", native_text(native_rows(), drop="psi0_rad")), "psi0_rad")
    expect(write(tmp_path, "b.track", native_text(native_rows(), closed="maybe")), "closed",
           "line 2")


def test_native_missing_column_and_few_points(tmp_path):
    text = native_text(native_rows()).replace("w_right_m", "w_r")
    expect(write(tmp_path, "m.track", text), "w_right_m", "missing column")
    expect(write(tmp_path, "f.track", native_text(native_rows(n=3))), "at least 4")


def test_native_closed_must_repeat_first_row(tmp_path):
    rows = native_rows()
    rows[-1] = "50.0,0.02,5,5"
    expect(write(tmp_path, "r.track", native_text(rows, closed="true")), "line 12", "repeat")


XML = """<circuit type="{kind}">
<data>
<arclength>0, 10, 20, 30, 40</arclength>
<centerline>
<x>0, 10, 20, 30, 40</x>
<y>0, 0, 0, 0, 0</y>
</centerline>
<left_boundary><x>0, 10, 20, 30, 40</x><y>-5, -5, -5, -5, -5</y></left_boundary>
<right_boundary><x>0, 10, 20, 30, 40</x><y>5, 5, 5, 5, 5</y></right_boundary>
<nl>5, 5, 5, 5, 5</nl>
<nr>{nr}</nr>
</data>
</circuit>
"""


def test_xml_valid_minimal_open_strip(tmp_path):
    t = load_track(write(tmp_path, "ok.xml", XML.format(kind="open", nr="5, 5, 5, 5, 5")))
    assert not t.closed and t.length == pytest.approx(40.0)
    # y south in the file: left_boundary at y = -5 (south) is at +5 north: the left side
    assert t.border_points("left", np.array([10.0]))[1][0] == pytest.approx(5.0)


@pytest.mark.parametrize("nr, parts", [
    ("5, 5, nan, 5, 5", ("'nr'", "line 11", "NaN")),
    ("5, 5, five, 5, 5", ("'nr'", "line 11", "'five'")),
    ("5, 5, 5, 5", ("'nr'", "4 values")),
    ("5, 5, 0, 5, 5", ("'nr'", "> 0")),
])
def test_xml_bad_values(tmp_path, nr, parts):
    expect(write(tmp_path, "b.xml", XML.format(kind="open", nr=nr)), *parts)


def test_xml_missing_tag_bad_type_non_increasing_and_malformed(tmp_path):
    good = XML.format(kind="open", nr="5, 5, 5, 5, 5")
    expect(write(tmp_path, "m.xml", good.replace("<nl>5, 5, 5, 5, 5</nl>", "")), "'nl'",
           "missing")
    expect(write(tmp_path, "t.xml", XML.format(kind="loop", nr="5, 5, 5, 5, 5")), "type",
           "line 1")
    expect(write(tmp_path, "s.xml", good.replace("0, 10, 20, 30", "0, 10, 10, 30", 1)),
           "arclength", "line 3", "not increasing")
    expect(write(tmp_path, "x.xml", good.replace("</nr>", "</nq>")), "malformed", "line 11")


def test_unknown_suffix_and_missing_file(tmp_path):
    p = write(tmp_path, "t.json", "{}")
    expect(p, "unknown track format suffix", ".json")
    expect(tmp_path / "absent.track", "file not found")
    expect(tmp_path / "absent.csv", "file not found")


def test_shipped_name_not_found_lists_available():
    with pytest.raises(TrackError) as info:
        load_track("monza_t1")
    msg = str(info.value)
    assert "'monza_t1'" in msg and "mugello_t1_t3" in msg and "simple_circuit" in msg
