"""midi_to_tab on MIDI files written here with mido."""

import subprocess
import sys
from pathlib import Path

import mido
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tool_paths import DRUM_TAB

from drum_motion import midi_to_tab

TPB = 480  # ticks per quarter note


def write_midi(path: Path, notes, bpm: float = 100.0, channel: int = 9) -> Path:
    """notes: (beat, note, velocity); each note lasts a 32nd."""
    track = mido.MidiTrack()
    track.append(mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm), time=0))
    track.append(mido.MetaMessage("time_signature", numerator=4, denominator=4, time=0))
    events = []
    for beat, note, velocity in notes:
        on = round(beat * TPB)
        events.append((on, 1, mido.Message("note_on", note=note, velocity=velocity, channel=channel)))
        events.append((on + TPB // 8, 0, mido.Message("note_off", note=note, velocity=0, channel=channel)))
    now = 0
    for tick, _, message in sorted(events, key=lambda e: (e[0], e[1])):
        track.append(message.copy(time=tick - now))
        now = tick
    midi = mido.MidiFile(ticks_per_beat=TPB)
    midi.tracks.append(track)
    midi.save(str(path))
    return path


def groove(tmp_path: Path) -> Path:
    notes = []
    for eighth in range(8):  # one bar of hi-hat eighths, a little early or late
        notes.append((eighth / 2 + (0.02 if eighth % 2 else -0.015 if eighth else 0.0), 42, 80))
    notes += [(1.0, 38, 110), (3.0, 38, 90), (2.25, 38, 25)]  # backbeat accent, normal, a ghost
    notes += [(0.0, 36, 100), (2.0, 36, 100)]  # kick: not in the kit
    notes += [(3.5, 39, 70)]  # hand clap: unmapped
    notes += [(3.5, 48, 120)]  # tom 1 with the hi-hat: left stick twice
    notes += [(4.0, 49, 127)]  # crash on the next downbeat
    return write_midi(tmp_path / "groove.mid", notes)


def run(args):
    return midi_to_tab.main([str(a) for a in args])


def rows_of(text: str):
    rows = {}
    for line in text.splitlines():
        if "|" in line and not line.startswith("#"):
            code, _, cells = line.partition("|")
            rows[code] = rows.get(code, "") + cells.replace("|", "")
    return rows


def test_converts_a_groove_quantised_to_the_grid(tmp_path, capsys):
    out = tmp_path / "groove.tab"
    assert run([groove(tmp_path), out, "--grid", "2"]) == 0
    text = out.read_text()
    assert "tempo: 100" in text and "grid: 2" in text and "lead_in: 1" in text
    rows = rows_of(text)
    assert rows["HH"] == "xxxxxxx-" + "--------"  # the last eighth lost to the louder tom
    assert rows["SD"] == "--X-g-x-" + "--------"  # 2.25 beats rounds to the cell of beat 2 at grid 2
    assert rows["T1"] == "-------X" + "--------"
    assert rows["CC"] == "--------" + "X-------"
    assert "BD" not in rows
    err = capsys.readouterr().err
    assert "skipped 2 x note 36 (bass drum (kick))" in err
    assert "skipped 1 x note 39" in err
    assert "cannot play T1 and HH at once; kept T1" in err
    assert not (tmp_path / "groove.tab.partial").exists()


@pytest.mark.skipif(not DRUM_TAB.exists(), reason="drum_tab is not built")
def test_the_tab_parses(tmp_path):
    out = tmp_path / "groove.tab"
    assert run([groove(tmp_path), out, "--grid", "4"]) == 0
    beats = subprocess.run([str(DRUM_TAB), "beats", str(out)], capture_output=True, text=True)
    assert beats.returncode == 0, beats.stderr
    lines = beats.stdout.strip().splitlines()
    assert lines[0] == "time,drum,stick,velocity"
    assert len(lines) - 1 == 7 + 3 + 1 + 1  # hi-hats, snares, tom, crash
    assert lines[1].startswith("1.000000,HH,left")


def test_map_option_adds_the_kick_and_velocity_thresholds_apply(tmp_path, capsys):
    out = tmp_path / "kick.tab"
    assert (
        run([groove(tmp_path), out, "--grid", "2", "--map", "36=T2", "--accent-from", "120", "--ghost-below", "30"])
        == 0
    )
    rows = rows_of(out.read_text())
    assert rows["T2"].startswith("x---x---")
    assert rows["SD"].startswith("--x---x-")  # 110 is no accent any more; the ghost gave way to T2
    assert rows["T1"].startswith("-------X")
    assert "the right stick cannot play T2 and SD at once; kept T2" in capsys.readouterr().err


def test_gmd_maps_the_td11_edge_notes(tmp_path):
    midi = write_midi(tmp_path / "gmd.mid", [(0.0, 22, 80), (1.0, 26, 80), (2.0, 58, 80)])
    assert run([midi, tmp_path / "plain.tab", "--grid", "1"]) == 1  # none of them is General MIDI's
    assert run([midi, tmp_path / "gmd.tab", "--grid", "1", "--gmd"]) == 0
    assert rows_of((tmp_path / "gmd.tab").read_text()) == {"HH": "xx--", "T2": "--x-"}


def test_bars_selects_a_slice(tmp_path):
    out = tmp_path / "slice.tab"
    assert run([groove(tmp_path), out, "--grid", "2", "--start-bar", "1", "--bars", "1"]) == 0
    assert rows_of(out.read_text()) == {"CC": "X-------"}


def test_a_broken_file_is_named_and_nothing_is_written(tmp_path, capsys):
    bad = tmp_path / "broken.mid"
    bad.write_bytes(b"MThd\x00\x00\x00\x06garbage")
    out = tmp_path / "broken.tab"
    assert run([bad, out]) == 1
    assert f"{bad}: not a readable MIDI file" in capsys.readouterr().err
    assert not out.exists() and not (tmp_path / "broken.tab.partial").exists()


def test_bad_options_are_named(tmp_path, capsys):
    assert run([groove(tmp_path), tmp_path / "x.tab", "--map", "36=BD"]) == 1
    assert "--map 36=BD: unknown drum 'BD'" in capsys.readouterr().err
    assert run([groove(tmp_path), tmp_path / "x.tab", "--grid", "0"]) == 1
    assert not (tmp_path / "x.tab").exists()


def test_no_drums_on_the_channel(tmp_path, capsys):
    midi = write_midi(tmp_path / "piano.mid", [(0.0, 60, 80)], channel=0)
    assert run([midi, tmp_path / "x.tab"]) == 1
    assert "no mapped drum notes on channel 10" in capsys.readouterr().err


def test_help():
    with pytest.raises(SystemExit) as e:
        midi_to_tab.main(["--help"])
    assert e.value.code == 0


# General MIDI grooves at their usual tempi, as a user's groove file would have them: (name, bpm, grid,
# notes over two bars). 42 closed hi-hat, 38 snare, 36 kick (not in the kit: dropped), 51 ride.
def gm_grooves():
    rock = (
        [(b / 2, 42, 90) for b in range(16)]
        + [(b, 38, 100) for b in (1, 3, 5, 7)]
        + [(b, 36, 100) for b in (0, 2, 4, 6)]
    )
    sixteenths = [(b / 4, 42, 80) for b in range(32)] + [(b, 38, 100) for b in (1, 3, 5, 7)]
    shuffle = [(b + t, 42, 85) for b in range(8) for t in (0.0, 2 / 3)] + [(b, 38, 105) for b in (1, 3, 5, 7)]
    funk = (
        [(b / 2, 42, 90) for b in range(16)]
        + [(b, 38, 120) for b in (1, 3, 5, 7)]
        + [(b + 0.75, 38, 25) for b in (1, 3, 5)]
        + [(b + 1.25, 38, 25) for b in (1, 5)]
    )
    ride = [(b + t, 51, 90) for b in range(8) for t in ((0.0,) if b % 2 == 0 else (0.0, 2 / 3))] + [
        (b, 42, 80) for b in (1, 3, 5, 7)
    ]
    return [
        ("rock", 120, 2, rock),
        ("sixteenths", 90, 4, sixteenths),
        ("shuffle", 84, 3, shuffle),
        ("funk", 96, 4, funk),
        ("jazz_ride", 120, 3, ride),
    ]


@pytest.mark.skipif(not DRUM_TAB.exists(), reason="drum_tab is not built")
@pytest.mark.parametrize("name,bpm,grid,notes", gm_grooves(), ids=[g[0] for g in gm_grooves()])
def test_a_gm_groove_at_its_usual_tempo_plays(tmp_path, name, bpm, grid, notes):
    midi = write_midi(tmp_path / f"{name}.mid", notes, bpm=bpm)
    out = tmp_path / f"{name}.tab"
    assert run([midi, out, "--grid", grid]) == 0
    check = subprocess.run([str(DRUM_TAB), "check", str(out)], capture_output=True, text=True)
    assert check.returncode == 0, out.read_text() + check.stderr + check.stdout
    beats = subprocess.run([str(DRUM_TAB), "beats", str(out)], capture_output=True, text=True).stdout
    # every note of the kit's drums became one beat (the kick is not in the kit)
    assert len(beats.strip().splitlines()) - 1 == sum(1 for _, note, _ in notes if note != 36)
