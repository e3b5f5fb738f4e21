"""Shared by the track tests: write a track file, and expect the loader's one-line error."""

import pytest

from moto_exu.track import TrackError, load_track


def write(tmp_path, name, text):
    """Write ``text`` to ``tmp_path/name``; returns the path."""
    path = tmp_path / name
    path.write_text(text)
    return path


def expect(path, *parts):
    """Loading ``path`` raises a one-line TrackError naming the file and each of ``parts``;
    returns the message."""
    with pytest.raises(TrackError) as info:
        load_track(path)
    msg = str(info.value)
    assert "\n" not in msg
    for part in (str(path), *parts):
        assert part in msg, msg
    return msg
