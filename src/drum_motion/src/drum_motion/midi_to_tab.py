"""Convert a General MIDI drum file (channel 10, e.g. the Groove MIDI Dataset's) into a drum tab.

GM notes are mapped to the kit (42/44/46 hi-hat, 38/40/37 snare, 49/57/55 crash, 51/59/53 ride,
48/50 tom 1, 45/47/43/41 tom 2); kick and unmapped notes are reported and skipped unless --map maps
them. Notes are quantised to a grid of cells per quarter note (in beats, so tempo changes keep the
grid), and MIDI velocity becomes ghost (g), normal (x) or accent (X). One stick cannot play two drums
in one cell: the louder note stays, the other is reported. The tab is written to OUT.partial and
renamed to OUT when complete.

Example: rosrun drum_motion midi_to_tab groove.mid tabs/groove.tab --grid 4 --bars 2
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .tab_files import DEFAULT_KIT, TabFileError, read_kit, write_atomically

GM_TO_KIT: dict[int, str] = {
    42: "HH",
    44: "HH",
    46: "HH",
    38: "SD",
    40: "SD",
    37: "SD",
    49: "CC",
    57: "CC",
    55: "CC",
    51: "RC",
    59: "RC",
    53: "RC",
    48: "T1",
    50: "T1",
    45: "T2",
    47: "T2",
    43: "T2",
    41: "T2",
}
# The Groove MIDI Dataset was played on a Roland TD-11, which adds edge and rim notes to GM.
GMD_EXTRA: dict[int, str] = {22: "HH", 26: "HH", 52: "CC", 58: "T2"}
GM_NAMES: dict[int, str] = {
    35: "acoustic bass drum (kick)",
    36: "bass drum (kick)",
    39: "hand clap",
    52: "chinese cymbal",
    54: "tambourine",
    56: "cowbell",
    58: "vibraslap",
    22: "hi-hat edge (Roland)",
    26: "hi-hat edge (Roland)",
}


class ConversionError(TabFileError):
    """A problem with the input or the options; the message names the file or option."""


@dataclass
class Conversion:
    """The tab text and what was left out on the way."""

    text: str
    notes: int = 0
    skipped: Counter = field(default_factory=Counter)  # GM note -> count
    dropped: list[str] = field(default_factory=list)  # same-stick clashes, one line each
    merged: int = 0  # notes that fell into an occupied cell


def parse_map(items: Sequence[str], kit_codes: Sequence[str], gmd: bool = False) -> dict[int, str]:
    """--map NOTE=CODE options on top of the GM defaults (and the TD-11 extras); CODE '-' skips the note."""
    mapping = dict(GM_TO_KIT)
    if gmd:
        mapping.update(GMD_EXTRA)
    for item in items:
        note, sep, code = item.partition("=")
        if not sep or not note.strip().isdigit() or not 0 <= int(note) <= 127:
            raise ConversionError(f"--map {item}: expected NOTE=CODE with NOTE 0..127, e.g. 36=SD")
        code = code.strip()
        if code == "-":
            mapping.pop(int(note), None)
        elif code not in kit_codes:
            raise ConversionError(f"--map {item}: unknown drum '{code}' (the kit has {' '.join(kit_codes)})")
        else:
            mapping[int(note)] = code
    return mapping


def mark_of(velocity: int, ghost_below: int, accent_from: int) -> str:
    if velocity < ghost_below:
        return "g"
    if velocity >= accent_from:
        return "X"
    return "x"


def convert(
    midi_path: Path,
    *,
    grid: int = 4,
    tempo: float | None = None,
    lead_in: float = 1.0,
    title: str | None = None,
    channel: int = 10,
    mapping: dict[int, str] | None = None,
    kit: Sequence[tuple[str, str]] = (),
    ghost_below: int = 40,
    accent_from: int = 100,
    start_bar: int = 0,
    bars: int | None = None,
    bars_per_line: int = 2,
) -> Conversion:
    """Quantise the drum notes of a MIDI file into tab text."""
    import mido

    try:
        midi = mido.MidiFile(str(midi_path))
    except (OSError, EOFError, ValueError, KeyError, IndexError) as e:
        raise ConversionError(f"{midi_path}: not a readable MIDI file ({e})") from e
    if midi.type == 2:
        raise ConversionError(f"{midi_path}: MIDI type 2 (independent sequences) is not supported")
    mapping = GM_TO_KIT if mapping is None else mapping
    stick_of = dict(kit)
    order = [code for code, _ in kit]

    ticks_per_beat = midi.ticks_per_beat
    first_tempo: int | None = None
    numerator, denominator = 4, 4
    # (cell, code) -> loudest velocity; cells count from the start of the file
    cells: dict[tuple[int, str], int] = {}
    result = Conversion(text="")
    ticks = 0
    for message in mido.merge_tracks(midi.tracks):
        ticks += message.time
        if message.type == "set_tempo" and first_tempo is None:
            first_tempo = message.tempo
        elif message.type == "time_signature" and ticks == 0:
            numerator, denominator = message.numerator, message.denominator
        elif message.type == "note_on" and message.velocity > 0 and message.channel == channel - 1:
            code = mapping.get(message.note)
            if code is None:
                result.skipped[message.note] += 1
                continue
            result.notes += 1
            cell = round(ticks * grid / ticks_per_beat)
            key = (cell, code)
            if key in cells:
                result.merged += 1
            cells[key] = max(cells.get(key, 0), message.velocity)
    if not cells:
        raise ConversionError(
            f"{midi_path}: no mapped drum notes on channel {channel}"
            + (f" ({sum(result.skipped.values())} notes skipped)" if result.skipped else "")
        )

    bpm = tempo if tempo is not None else mido.tempo2bpm(first_tempo if first_tempo else 500000)
    cells_per_bar = max(1, round(numerator * grid * 4 / denominator))
    first = start_bar * cells_per_bar
    last_cell = max(c for c, _ in cells)
    total_bars = last_cell // cells_per_bar + 1 - start_bar
    if total_bars <= 0:
        raise ConversionError(
            f"{midi_path}: --start-bar {start_bar} is past the last note (bar {last_cell // cells_per_bar})"
        )
    n_bars = total_bars if bars is None else min(bars, total_bars)
    end = first + n_bars * cells_per_bar

    # One drum per stick per cell: the loudest stays.
    by_cell: dict[int, dict[str, int]] = {}
    for (cell, code), velocity in cells.items():
        if first <= cell < end:
            by_cell.setdefault(cell - first, {})[code] = velocity
    for cell, drums in sorted(by_cell.items()):
        for stick in sorted({stick_of.get(c, c) for c in drums}):
            same = sorted(
                (c for c in drums if stick_of.get(c, c) == stick),
                key=lambda c: (-drums[c], order.index(c) if c in order else 99),
            )
            for loser in same[1:]:
                result.dropped.append(
                    f"cell {cell}: the {stick} stick cannot play {same[0]} and {loser} at once; "
                    f"kept {same[0]} (velocity {drums[same[0]]}), dropped {loser} "
                    f"(velocity {drums[loser]})"
                )
                del drums[loser]

    rows = [code for code in order if any(code in d for d in by_cell.values())]
    rows += sorted({c for d in by_cell.values() for c in d} - set(rows))
    lines = [
        f"# Converted from {midi_path.name} by midi_to_tab: {result.notes} notes"
        + (f", {sum(result.skipped.values())} skipped" if result.skipped else "")
        + (f", {len(result.dropped)} dropped (one drum per stick per cell)" if result.dropped else ""),
        f"title: {title if title else midi_path.stem}",
        f"tempo: {bpm:.6g}",
        f"grid: {grid}",
        f"lead_in: {lead_in:g}",
    ]
    for line_start in range(0, n_bars, bars_per_line):
        lines.append("")
        line_bars = range(line_start, min(n_bars, line_start + bars_per_line))
        for code in rows:
            bars_text = []
            for bar in line_bars:
                bars_text.append(
                    "".join(
                        mark_of(by_cell[c][code], ghost_below, accent_from) if code in by_cell.get(c, {}) else "-"
                        for c in range(bar * cells_per_bar, (bar + 1) * cells_per_bar)
                    )
                )
            lines.append(f"{code}|" + "|".join(bars_text) + "|")
    result.text = "\n".join(lines) + "\n"
    return result


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="midi_to_tab", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("midi", type=Path, help="General MIDI drum file")
    parser.add_argument("out", type=Path, help="tab to write")
    parser.add_argument("--grid", type=int, default=4, help="cells per quarter note (default 4: sixteenths)")
    parser.add_argument(
        "--tempo",
        type=float,
        help="tab tempo in quarter notes per minute (default: the file's first); a lower one slows "
        "the groove down to what the arm plays (check with drum_tab check)",
    )
    parser.add_argument("--lead-in", type=float, default=1.0, help="seconds before the first cell (default 1.0)")
    parser.add_argument("--title", help="tab title (default: the file name)")
    parser.add_argument("--channel", type=int, default=10, help="MIDI channel of the drums, 1..16 (default 10)")
    parser.add_argument(
        "--map",
        action="append",
        default=[],
        metavar="NOTE=CODE",
        help="map a GM note to a kit code (e.g. 36=SD), or skip it with NOTE=-; repeatable",
    )
    parser.add_argument(
        "--gmd",
        action="store_true",
        help="also map the Groove MIDI Dataset's Roland TD-11 notes: 22/26 hi-hat edge, "
        "52 crash 2 edge, 58 floor tom rim",
    )
    parser.add_argument("--ghost-below", type=int, default=40, help="MIDI velocity below which a note is a ghost")
    parser.add_argument("--accent-from", type=int, default=100, help="MIDI velocity from which a note is an accent")
    parser.add_argument("--start-bar", type=int, default=0, help="first bar to convert, from 0")
    parser.add_argument("--bars", type=int, help="number of bars to convert (default: all)")
    parser.add_argument("--bars-per-line", type=int, default=2, help="bars per block of the tab (default 2)")
    parser.add_argument("--kit", type=Path, default=DEFAULT_KIT, help="kit.yaml (default: drum_description's)")
    args = parser.parse_args(argv)
    try:
        if not 1 <= args.grid <= 32:
            raise ConversionError(f"--grid {args.grid}: must be 1..32")
        if not 1 <= args.channel <= 16:
            raise ConversionError(f"--channel {args.channel}: must be 1..16")
        if args.tempo is not None and not 0 < args.tempo <= 400:
            raise ConversionError(f"--tempo {args.tempo}: must be in (0, 400]")
        if (
            args.lead_in < 0
            or args.start_bar < 0
            or (args.bars is not None and args.bars < 1)
            or args.bars_per_line < 1
        ):
            raise ConversionError("--lead-in and --start-bar must not be negative, --bars and --bars-per-line positive")
        kit = read_kit(args.kit)
        result = convert(
            args.midi,
            grid=args.grid,
            tempo=args.tempo,
            lead_in=args.lead_in,
            title=args.title,
            channel=args.channel,
            mapping=parse_map(args.map, [c for c, _ in kit], args.gmd),
            kit=kit,
            ghost_below=args.ghost_below,
            accent_from=args.accent_from,
            start_bar=args.start_bar,
            bars=args.bars,
            bars_per_line=args.bars_per_line,
        )
        write_atomically(args.out, result.text)
    except TabFileError as e:
        print(f"midi_to_tab: {e}", file=sys.stderr)
        return 1
    for note, count in sorted(result.skipped.items()):
        name = GM_NAMES.get(note, "not in the kit")
        print(
            f"midi_to_tab: {args.midi}: skipped {count} x note {note} ({name}); --map {note}=CODE maps it",
            file=sys.stderr,
        )
    for line in result.dropped:
        print(f"midi_to_tab: {args.midi}: {line}", file=sys.stderr)
    if result.merged:
        print(
            f"midi_to_tab: {args.midi}: {result.merged} notes fell into a cell already played by the same drum",
            file=sys.stderr,
        )
    print(f"wrote {args.out} ({result.notes} notes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
