"""drum_tab check / beats / limits as a recording script uses them (no ROS master)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tool_paths import DRUM_TAB, TABS

pytestmark = pytest.mark.skipif(not DRUM_TAB.exists(), reason="drum_tab is not built")


def drum_tab(*args):
    return subprocess.run([str(DRUM_TAB), *[str(a) for a in args]], capture_output=True, text=True)


def test_beats_prints_csv():
    run = drum_tab("beats", TABS / "rock_basic.tab")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.strip().splitlines()
    assert lines[0] == "time,drum,stick,velocity"
    assert lines[1] == "1.000000,HH,left,0.70"
    assert len(lines) - 1 == 14 + 4 + 1


def test_check_summarises_a_playable_tab():
    run = drum_tab("check", TABS / "rock_basic.tab")
    assert run.returncode == 0, run.stderr
    assert "beats per drum: SD 4 HH 14 T1 1" in run.stdout
    assert "fastest interval per stick: left 0.500 s" in run.stdout
    assert "19/19 beats hit on time" in run.stdout


def test_check_refuses_an_infeasible_tab_naming_the_beat(tmp_path):
    tab = tmp_path / "fast.tab"
    tab.write_text("title: fast\ntempo: 120\ngrid: 8\n\nHH|xxxx|\n")  # 32nd notes: 16 a second on one stick
    run = drum_tab("check", tab)
    assert run.returncode == 1
    assert re.match(rf"{re.escape(str(tab))}:5:5: beat 2, HH at 1\.06[23] s, left stick: needs ", run.stderr), (
        run.stderr
    )
    assert run.stdout == ""


def test_check_refuses_a_malformed_tab_naming_line_and_column(tmp_path):
    tab = tmp_path / "bad.tab"
    tab.write_text("tempo: 100\ngrid: 4\nSD|x-y-|\n")
    run = drum_tab("check", tab)
    assert run.returncode == 1
    assert run.stderr.strip() == f"{tab}:3:6: unknown cell 'y' (- rest, x/o hit, X/O accent, g ghost)"


def test_a_missing_urdf_is_named(tmp_path):
    run = drum_tab("check", TABS / "rock_basic.tab", "--urdf", tmp_path / "none.urdf")
    assert run.returncode == 1
    assert f"{tmp_path / 'none.urdf'}: cannot open the URDF" in run.stderr


def test_usage_errors_exit_2():
    assert drum_tab().returncode == 2
    assert drum_tab("frobnicate", "x").returncode == 2
    assert drum_tab("--help").returncode == 0
