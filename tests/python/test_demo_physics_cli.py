"""``partgrasp demo synthesize`` and ``partgrasp demo replay`` end to end on a one-step task."""

from __future__ import annotations

import pytest

from partgrasp.cli import main
from partgrasp.demo.actions_io import load_actions

TASK = """
name = "one-step"
[[objects]]
name = "cup"
position = [0.0, 0.05]

[[steps]]
label = "P"
object = "cup"
part = "body"
relation = "on_ground"
goal = [0.15, 0.12]
"""


@pytest.mark.slow
def test_synthesize_then_replay(tmp_path, capsys):
    task = tmp_path / "task.toml"
    task.write_text(TASK)
    rec, first, second = tmp_path / "d.pgrec", tmp_path / "a1.json", tmp_path / "a2.json"
    png = tmp_path / "frames.png"
    assert main(["demo", "synthesize", "--script", str(task), "--seed", "5", "-o", str(rec),
                 "--actions", str(first)]) == 0
    frames = tmp_path / "frames"
    assert main(["demo", "replay", str(rec), "-o", str(second), "--png", str(png),
                 "--frames", str(frames), "--per-action", "2"]) == 0
    out = capsys.readouterr().out
    assert "real time" in out
    # The grasp and the carry of the one action, one PNG each.
    assert sorted(p.name for p in frames.iterdir()) == ["frame_000.png", "frame_001.png"]
    assert (frames / "frame_000.png").read_bytes() != (frames / "frame_001.png").read_bytes()
    # The recording carries its task script: the replay rebuilt the same scene by itself and
    # recognised what the live synthesis recognised.
    a1, a2 = load_actions(first), load_actions(second)
    assert [a.key for a in a1] == [a.key for a in a2] == [("cup", "body", "on_ground", None, False)]
    assert png.stat().st_size > 10_000


def test_replay_of_a_missing_file_is_a_clean_error(tmp_path, capsys):
    assert main(["demo", "replay", str(tmp_path / "nope.pgrec"), "-o", str(tmp_path / "a.json")]) == 2
    assert "nope.pgrec" in capsys.readouterr().err
