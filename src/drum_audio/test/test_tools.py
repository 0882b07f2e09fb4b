"""synth_score and bag_to_wav from the command line: what they write, and how they fail."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import soundfile

FIXTURES = Path(__file__).resolve().parent / "fixtures"
KIT = Path(__file__).resolve().parents[2] / "drum_description" / "config" / "kit.yaml"
RATE = 44100

pytestmark = pytest.mark.skipif(
    shutil.which("rosrun") is None, reason="needs the built workspace (source devel/setup.bash)"
)


def run(*args, check=False):
    result = subprocess.run(["rosrun", "drum_audio", *map(str, args)], capture_output=True, text=True, timeout=60)
    if check:
        assert result.returncode == 0, result.stderr
    return result


def sample_at(seconds: float) -> int:
    ns = round(seconds * 1e9)
    return (ns * RATE + 500_000_000) // 1_000_000_000


def onsets(audio: np.ndarray, silence: int = RATE // 10) -> list:
    nz = np.flatnonzero(audio)
    return [int(nz[0])] + [int(nz[i]) for i in range(1, len(nz)) if nz[i] - nz[i - 1] > silence]


def no_output(path: Path) -> bool:
    return not path.exists() and not Path(str(path) + ".partial").exists()


@pytest.mark.parametrize("tool", ["synth_score", "bag_to_wav"])
def test_help(tool):
    result = run(tool, "--help")
    assert result.returncode == 0
    assert result.stdout.startswith(f"usage: {tool}")


def test_synth_score_puts_onsets_at_the_tabs_beat_times(tmp_path):
    out = tmp_path / "sparse.wav"
    run("synth_score", FIXTURES / "sparse.tab", out, "--noise", "0", check=True)
    audio, rate = soundfile.read(out, dtype="float32")
    assert rate == RATE
    assert soundfile.info(str(out)).subtype == "FLOAT"
    # cell k at lead_in + k * 60 / (tempo * grid) = 0.5 + 3k s; the tab plus the 1 s tail.
    beats = [0.5 + 3 * k for k in (0, 1, 2, 3, 4, 6)]
    assert len(audio) == sample_at(0.5 + 7 * 3 + 1.0)
    assert onsets(audio) == [sample_at(t) for t in beats]
    assert np.max(np.abs(audio)) <= 1.0
    assert no_output(tmp_path / "unused.wav")
    assert not Path(str(out) + ".partial").exists()


def test_synth_score_noise_floor_and_seed(tmp_path):
    tab = FIXTURES / "short_groove.tab"
    paths = {name: tmp_path / f"{name}.wav" for name in ("a", "b", "seed5", "quiet")}
    run("synth_score", tab, paths["a"], check=True)
    run("synth_score", tab, paths["b"], "--seed", "0", check=True)
    run("synth_score", tab, paths["seed5"], "--seed", "5", check=True)
    run("synth_score", tab, paths["quiet"], "--noise", "0", check=True)
    a, b, seed5, quiet = (soundfile.read(p, dtype="float32")[0] for p in paths.values())
    assert np.array_equal(a, b)
    assert not np.array_equal(a, seed5)
    lead = sample_at(0.25)  # before the first beat: the noise floor alone, or digital silence
    assert np.sqrt(np.mean(a[:lead].astype(np.float64) ** 2)) == pytest.approx(0.003, rel=0.2)
    assert not np.any(quiet[:lead])
    assert onsets(quiet)[0] == lead


def test_synth_score_renders_a_kits_own_sample(tmp_path):
    # A relative `sample:` path is read next to the kit file.
    click = np.zeros(400, dtype=np.float32)
    click[:200] = np.linspace(0.8, 0.0, 200, dtype=np.float32)
    soundfile.write(tmp_path / "click.wav", click, 22050, subtype="FLOAT")  # resampled to 44.1 kHz
    kit = KIT.read_text().replace("gain: 1.0}", "gain: 1.0, sample: click.wav}", 1)
    assert "sample: click.wav" in kit
    (tmp_path / "kit.yaml").write_text(kit)
    out = tmp_path / "out.wav"
    run(
        "synth_score",
        FIXTURES / "sparse.tab",
        out,
        "--noise",
        "0",
        "--kit",
        tmp_path / "kit.yaml",
        "--duration",
        "1",
        check=True,
    )
    audio, _ = soundfile.read(out, dtype="float32")
    start = sample_at(0.5)
    assert not np.any(audio[:start])
    played = audio[start : start + 800]
    assert np.argmax(np.abs(played)) < 5  # the ramp's top comes first
    assert np.count_nonzero(np.abs(played) > 1e-4) == pytest.approx(400, abs=30)  # 200 samples at 22.05 kHz


def test_synth_score_errors_name_the_file_and_leave_no_output(tmp_path):
    out = tmp_path / "out.wav"
    bad = run("synth_score", FIXTURES / "bad_cell.tab", out)
    assert bad.returncode != 0
    assert "bad_cell.tab:5:8" in bad.stderr
    assert no_output(out)

    missing = run("synth_score", tmp_path / "none.tab", out)
    assert missing.returncode != 0 and "none.tab" in missing.stderr
    assert no_output(out)

    kit = KIT.read_text().replace("gain: 1.0}", "gain: 1.0, sample: gone.wav}", 1)
    (tmp_path / "kit.yaml").write_text(kit)
    no_sample = run("synth_score", FIXTURES / "sparse.tab", out, "--kit", tmp_path / "kit.yaml")
    assert no_sample.returncode != 0
    assert str(tmp_path / "gone.wav") in no_sample.stderr and "drum SD" in no_sample.stderr
    assert no_output(out)

    usage = run("synth_score", FIXTURES / "sparse.tab")
    assert usage.returncode == 2 and "expected TAB and OUT.wav" in usage.stderr
    assert run("synth_score", FIXTURES / "sparse.tab", out, "--noise", "loud").returncode == 2
    for seed in ("1e3", "-1", "2147483648"):  # the node's ~seed is an int: only seeds it can replay
        bad = run("synth_score", FIXTURES / "sparse.tab", out, "--seed", seed)
        assert bad.returncode == 2 and f"got '{seed}'" in bad.stderr, bad.stderr

    unwritable = run("synth_score", FIXTURES / "sparse.tab", tmp_path / "no" / "dir" / "out.wav")
    assert unwritable.returncode != 0 and "out.wav.partial" in unwritable.stderr


# --- bag_to_wav -----------------------------------------------------------------------------------------


def write_bag(path: Path, chunks, topic="/drum/audio", rate=RATE, extra_topic=True):
    import rosbag
    import rospy

    from drum_msgs.msg import AudioChunk, DrumHits

    with rosbag.Bag(str(path), "w") as bag:
        for k, (first, samples) in enumerate(chunks):
            msg = AudioChunk(sample_rate=rate, first_sample=first, samples=list(samples))
            bag.write(topic, msg, rospy.Time(1 + k))
        if extra_topic:
            bag.write("/drum/hits", DrumHits(), rospy.Time(1))


def test_bag_to_wav_writes_the_stream(tmp_path):
    rng = np.random.default_rng(1)
    parts = [rng.uniform(-1, 1, 441).astype(np.float32) for _ in range(3)]
    write_bag(tmp_path / "t.bag", [(441 + 441 * k, p) for k, p in enumerate(parts)])
    out = tmp_path / "t.wav"
    result = run("bag_to_wav", tmp_path / "t.bag", out, check=True)
    audio, rate = soundfile.read(out, dtype="float32")
    assert rate == RATE and np.array_equal(audio, np.concatenate(parts))
    assert "0 gaps" in result.stderr
    run("bag_to_wav", tmp_path / "t.bag", out, "--from-zero", check=True)
    padded, _ = soundfile.read(out, dtype="float32")
    assert np.array_equal(padded, np.concatenate([np.zeros(441, np.float32)] + parts))


def test_bag_to_wav_fills_a_gap_with_silence_and_says_so(tmp_path):
    write_bag(tmp_path / "g.bag", [(0, np.full(100, 0.5, np.float32)), (150, np.full(100, -0.5, np.float32))])
    result = run("bag_to_wav", tmp_path / "g.bag", tmp_path / "g.wav", check=True)
    assert "gap of 50 samples before sample 150" in result.stderr
    audio, _ = soundfile.read(tmp_path / "g.wav", dtype="float32")
    assert len(audio) == 250 and not np.any(audio[100:150]) and audio[150] == -0.5


def test_bag_to_wav_errors_name_the_bag_and_leave_no_output(tmp_path):
    out = tmp_path / "out.wav"
    write_bag(tmp_path / "none.bag", [], extra_topic=True)
    empty = run("bag_to_wav", tmp_path / "none.bag", out)
    assert empty.returncode != 0
    assert "none.bag: no messages on /drum/audio (topics in the bag: /drum/hits)" in empty.stderr
    assert no_output(out)

    write_bag(tmp_path / "full.bag", [(441 * k, np.zeros(441, np.float32)) for k in range(200)])
    data = (tmp_path / "full.bag").read_bytes()
    (tmp_path / "cut.bag").write_bytes(data[: len(data) // 2])
    cut = run("bag_to_wav", tmp_path / "cut.bag", out)
    assert cut.returncode != 0 and "cut.bag" in cut.stderr
    assert no_output(out)

    (tmp_path / "text.bag").write_text("not a bag\n")
    text = run("bag_to_wav", tmp_path / "text.bag", out)
    assert text.returncode != 0 and "text.bag" in text.stderr
    assert no_output(out)

    write_bag(tmp_path / "overlap.bag", [(0, np.zeros(100, np.float32)), (50, np.zeros(100, np.float32))])
    overlap = run("bag_to_wav", tmp_path / "overlap.bag", out)
    assert overlap.returncode != 0 and "overlaps" in overlap.stderr
    assert no_output(out)

    missing = run("bag_to_wav", tmp_path / "missing.bag", out)
    assert missing.returncode != 0 and "missing.bag" in missing.stderr
