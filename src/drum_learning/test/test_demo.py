"""demo: the learning stages on a given (synthetic) dataset: both networks trained on the demo's CPU-sized
config within a tiny budget, the evaluation and report written, the headline printed."""

import json
from pathlib import Path

from drum_learning import demo


def test_demo_learning_stages(bag_dir: Path, tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.setitem(demo.DEMO_MODEL, "val_fraction", 0.0)  # 4 tabs: 3 to train, 1 held out
    monkeypatch.setitem(demo.DEMO_MODEL, "test_fraction", 0.25)
    monkeypatch.setitem(demo.DEMO_MODEL, "window", 16)
    monkeypatch.setattr(demo, "EVENT_WINDOW", 16)  # 1 s trials of 50 frames
    monkeypatch.setattr(demo, "EVENT_STRIDE", 8)
    out = tmp_path / "demo"
    assert (
        demo.main(
            [
                "--out",
                str(out),
                "--dataset",
                str(bag_dir),
                "--epochs",
                "1",
                "--bilstm-epochs",
                "2",
                "--tabs",
                "",
                "--no-closed-loop",
                "-j",
                "1",
            ]
        )
        == 0
    )
    for name in (
        "model.pt",
        "model_bilstm.pt",
        "event_net_image.pt",
        "event_net_audio.pt",
        "metrics.json",
        "report.md",
        "fig_reconstructions.png",
        "fig_lstm_vs_bilstm.png",
        "demo_timings.json",
    ):
        assert (out / name).is_file(), name
    m = json.loads((out / "metrics.json").read_text())
    assert set(m["by_model"]) == {"lstm", "bilstm"} and m["models"]["bilstm"]["bidirectional"]
    assert m["models"]["events_image"]["image_size"] == 64  # the camera's own frames
    printed = capsys.readouterr().out
    assert "drum_learning evaluation: headline" in printed and "stage times (budget)" in printed
    # a rerun resumes: both networks are trained already, so it goes straight to the evaluation
    trained = {p: p.stat().st_mtime_ns for p in (out / "train").rglob("checkpoint_last.pt")}
    assert len(trained) == 2
    assert (
        demo.main(
            [
                "--out",
                str(out),
                "--dataset",
                str(bag_dir),
                "--epochs",
                "1",
                "--bilstm-epochs",
                "2",
                "--tabs",
                "",
                "--no-closed-loop",
                "-j",
                "1",
            ]
        )
        == 0
    )
    assert {p: p.stat().st_mtime_ns for p in trained} == trained
