"""random_tab: deterministic from its seed, within the stroke limits, playable."""

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tool_paths import DRUM_TAB, KIT

from drum_motion import random_tab


def generate(tmp_path, *args, name="r.tab"):
    out = tmp_path / name
    return random_tab.main([str(out), *[str(a) for a in args]]), out


def beats_of(path):
    run = subprocess.run([str(DRUM_TAB), "beats", str(path)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return [line.split(",") for line in run.stdout.strip().splitlines()[1:]]


def test_the_same_seed_gives_the_same_tab(tmp_path):
    rc1, a = generate(tmp_path, "--seed", 11, "--no-check", name="a.tab")
    rc2, b = generate(tmp_path, "--seed", 11, "--no-check", name="b.tab")
    rc3, c = generate(tmp_path, "--seed", 12, "--no-check", name="c.tab")
    assert rc1 == rc2 == rc3 == 0
    assert a.read_text() == b.read_text()
    assert a.read_text() != c.read_text()


@pytest.mark.skipif(not DRUM_TAB.exists(), reason="drum_tab is not built")
def test_draws_keep_the_intervals_and_the_stroke_limits(tmp_path):
    limits = random_tab.read_limits(random_tab.DEFAULT_LIMITS)
    for seed in range(20):
        rc, out = generate(tmp_path, "--seed", seed, "--no-check", "--marks", "mixed")
        assert rc == 0
        beats = beats_of(out)
        assert beats
        for stick in ("left", "right"):
            own = [(float(t), d) for t, d, s, _ in beats if s == stick]
            assert not own or limits.first_ok(own[0][1], own[0][0]), (seed, own[0])
            for (t0, d0), (t1, d1) in zip(own, own[1:]):
                assert 0.4 - 1e-6 <= t1 - t0 <= 0.9 + 1e-6
                assert limits.change_ok(d0, d1, t1 - t0), (seed, d0, d1, t1 - t0)
        assert max(float(t) for t, *_ in beats) < 3.0


@pytest.mark.skipif(not DRUM_TAB.exists(), reason="drum_tab is not built")
def test_checked_draws_are_playable(tmp_path, monkeypatch):
    monkeypatch.setenv("DRUM_TAB", str(DRUM_TAB))
    for seed in (1, 2, 3):
        rc, out = generate(tmp_path, "--seed", seed, "--marks", "mixed")
        assert rc == 0
        check = subprocess.run([str(DRUM_TAB), "check", str(out)], capture_output=True, text=True)
        assert check.returncode == 0, check.stderr


def test_one_stick_and_chosen_drums(tmp_path):
    rc, out = generate(tmp_path, "--seed", 5, "--no-check", "--sticks", "left", "--drums", "HH,T1")
    assert rc == 0
    rows = [line.split("|")[0] for line in out.read_text().splitlines() if "|" in line]
    assert set(rows) <= {"HH", "T1"}


def test_bad_options_are_named(tmp_path, capsys):
    rc, out = generate(tmp_path, "--seed", 1, "--no-check", "--drums", "HH,BD")
    assert rc == 1 and "--drums: unknown BD" in capsys.readouterr().err
    rc, out = generate(tmp_path, "--seed", 1, "--no-check", "--min-interval", "0.42", "--max-interval", "0.48")
    assert rc == 1 and "no whole number of cells" in capsys.readouterr().err
    rc, out = generate(tmp_path, "--seed", 1, "--no-check", "--kit", KIT.parent / "missing.yaml")
    assert rc == 1 and "missing.yaml: cannot read the kit" in capsys.readouterr().err
    assert not out.exists() and not out.with_name(out.name + ".partial").exists()


def test_help():
    with pytest.raises(SystemExit) as e:
        random_tab.main(["--help"])
    assert e.value.code == 0
