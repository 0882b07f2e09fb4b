"""report.md and its figures (matplotlib, Agg) from the evaluation's metrics and material.

Figures (PNG, each written as *.partial and renamed):
- fig_reconstructions.png: the paper's Fig. 2 right: ground truth vs reconstructions of images and spectrograms
  of a held-out trial with modalities dropped;
- fig_joint_trajectories.png: desired (recorded) vs generated joint angles from audio alone (LSTM, BiLSTM), and
  when the loop was closed, what was sent to the simulator and what it executed;
- fig_timing_errors.png: hit - beat timing errors of each closed-loop method;
- fig_lstm_vs_bilstm.png: cross-modal reconstruction and closed-loop F1 of the two networks;
- fig_reconstruction_matrix.png: MSE over the training mean for every input subset and output modality;
- fig_retrieval.png: cross-modal retrieval R@1 / R@5;
- fig_closed_loop_roll.png: beats vs hits of one held-out tab for each method;
- fig_tip_heights.png: generated vs desired: the stick tips' heights over their drums, recorded and as each input's
  learned motion played them, with the beats and hits.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..io.bagreader import NS
from ..nets import inference

MODALITY_LABEL = {"image": "image", "audio": "audio", "joints": "joints", "tactile": "tactile"}


def num(x: Any) -> float:
    """A ratio from metrics.json: null stands for an infinite one (a zero baseline)."""
    return float("inf") if x is None else float(x)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "figure.dpi": 100,
            "axes.spines.top": False,
            "axes.spines.right": False,
            "axes.titlesize": 10,
            "axes.labelsize": 9,
            "xtick.labelsize": 8,
            "ytick.labelsize": 8,
            "legend.fontsize": 8,
        }
    )
    return plt


def save(fig: Any, path: Path) -> str:
    plt = _plt()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    partial = path.with_name(path.name + ".partial")
    partial.write_bytes(buffer.getvalue())
    os.replace(partial, path)
    return path.name


# ---------------------------------------------------------------- figures


def pick_trial(held: Any):
    """The held-out trial with the most hits (a clear example)."""
    return max(held.test, key=lambda t: (t.hit_stamp_ns.size, -len(t.bag)))


def fig_reconstructions(out: Path, held: Any) -> str | None:
    plt = _plt()
    trial = pick_trial(held)
    loaded = held.loaded
    rows = [("ground truth", None), ("all inputs", loaded.modalities)] + [
        (f"{m} only", (m,)) for m in loaded.modalities
    ]
    if trial.hit_frame.size >= 2:
        a, b = int(trial.hit_frame[0]), int(trial.hit_frame[min(1, trial.hit_frame.size - 1)])
    else:
        energy = trial.audio_logmel.mean(axis=(1, 2))
        a, b = sorted(np.argsort(energy)[-2:].tolist())
    if a == b:
        b = min(trial.n_frames - 1, a + 5)
    recs = {name: (None if inputs is None else inference.encode_trial(loaded, trial, inputs)) for name, inputs in rows}
    spec_gt = np.concatenate(list(trial.audio_logmel), axis=1)  # (M, N*C)
    vmin, vmax = np.percentile(spec_gt, 2), np.percentile(spec_gt, 99.5)
    fig, axes = plt.subplots(len(rows), 3, figsize=(11, 1.9 * len(rows)), gridspec_kw={"width_ratios": [1, 1, 4.5]})
    for r, (name, _) in enumerate(rows):
        rec = recs[name]
        images = trial.image if rec is None else rec.image
        spec = spec_gt if rec is None else np.concatenate(list(rec.audio_logmel), axis=1)
        for col, k in enumerate((a, b)):
            ax = axes[r, col]
            ax.imshow(images[k], interpolation="nearest")
            ax.set_xticks([])
            ax.set_yticks([])
            if r == 0:
                ax.set_title(f"frame {k} ({(trial.frame_stamp_ns[k] - trial.trial_start_ns) / NS:.2f} s)")
            if col == 0:
                ax.set_ylabel(name, fontsize=9)
        ax = axes[r, 2]
        ax.imshow(
            spec,
            origin="lower",
            aspect="auto",
            cmap="magma",
            vmin=vmin,
            vmax=vmax,
            extent=(0, trial.n_frames, 0, spec.shape[0]),
        )
        for k in (a, b):
            ax.axvline(k + 0.5, color="cyan", lw=0.8, alpha=0.8)
        ax.set_yticks([])
        if r == 0:
            ax.set_title("log-mel spectrogram (frames; cyan: the two frames shown)")
        if r == len(rows) - 1:
            ax.set_xlabel("frame")
        else:
            ax.set_xticks([])
    fig.suptitle(
        f"Held-out trial '{trial.title}': ground truth and reconstructions with modalities dropped ({held.label})",
        fontsize=11,
    )
    fig.tight_layout()
    return save(fig, out / "fig_reconstructions.png")


def _joint_panels(trial: Any, n: int = 4) -> list[int]:
    var = trial.joint_position.var(axis=0)
    return sorted(np.argsort(var)[::-1][:n].tolist())


def fig_joint_trajectories(out: Path, held: Sequence[Any], material: dict[str, Any]) -> str | None:
    plt = _plt()
    case = next((c for c in material.get("cases", []) if c.kind == "heldout" and c.video_trial is not None), None)
    trial = case.video_trial if case is not None else pick_trial(held[0])
    joints = _joint_panels(trial)
    names = trial.joints
    t = (trial.frame_stamp_ns - trial.trial_start_ns) / NS
    fig, axes = plt.subplots(len(joints), 1, figsize=(11, 2.0 * len(joints)), sharex=True)
    axes = np.atleast_1d(axes)
    generated = {h.label: inference.encode_trial(h.loaded, trial, ("audio",)).joints for h in held}
    sent, executed = None, None
    if case is not None:
        label = held[0].label
        p = next(
            (
                p
                for p in material["planned"]
                if p.case == case.name and p.input == "audio" and p.model == label and p.method == "network"
            ),
            None,
        )
        if p is not None:
            sent = p.job.trajectory
            r = material["results"].get(p.job.name)
            executed = r if r is not None and r.ok else None
    beats = (trial.beat_stamp_ns - trial.trial_start_ns) / NS
    for ax, j in zip(axes, joints):
        ax.plot(t, trial.joint_position[:, j], color="black", lw=2.0, label="desired (recorded)")
        for i, (label, q) in enumerate(generated.items()):
            ax.plot(t, q[:, j], color=f"C{i}", lw=1.2, label=f"generated from audio ({label})")
        if sent is not None:
            col = list(sent.joint_names).index(names[j])
            ax.plot(
                sent.time_from_start_s,
                sent.positions[:, col],
                color="C2",
                lw=1.0,
                ls="--",
                label="sent to the simulator",
            )
        if executed is not None:
            ax.plot(
                executed.joint_time_s,
                executed.joint_position[:, j],
                color="C3",
                lw=1.0,
                ls=":",
                label="executed in the simulator",
            )
        for b in beats:
            ax.axvline(b, color="grey", lw=0.5, alpha=0.5)
        ax.set_ylabel(f"{names[j]} (rad)")
        ax.grid(alpha=0.2)
    axes[0].legend(loc="upper right", ncol=3)
    axes[-1].set_xlabel("time from the trial start (s); grey: the beats")
    fig.suptitle(f"Desired vs generated joint trajectories, held-out tab '{trial.title}'", fontsize=11)
    fig.tight_layout()
    return save(fig, out / "fig_joint_trajectories.png")


def fig_timing_errors(out: Path, result: dict[str, Any]) -> str | None:
    cl = result.get("closed_loop", {})
    methods = cl.get("audio", {}).get("methods", {})
    series = {m: v.get("timing_errors_ms", []) for m, v in methods.items() if v.get("timing_errors_ms")}
    replay = cl.get("conversion_replay", {}).get("timing_errors_ms")
    if replay:
        series["recorded command (conversion replay)"] = replay
    if not series:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 3.6))
    bins = np.arange(-50, 52.5, 2.5)
    best = cl["audio"].get("learned_motion", {}).get("method")
    for i, (m, e) in enumerate(sorted(series.items())):
        ax.hist(
            e,
            bins=bins,
            histtype="stepfilled" if m == best else "step",
            alpha=0.35 if m == best else 1.0,
            color=f"C{i}",
            lw=1.5,
            label=f"{m} (n={len(e)}, mean |e| {np.mean(np.abs(e)):.1f} ms)",
        )
    for x in (-20, 20):
        ax.axvline(x, color="grey", ls="--", lw=0.8)
    ax.set(
        xlabel="hit - beat (ms), matches within 50 ms on the right drum; dashed: ±20 ms",
        ylabel="hits",
        title="Closed loop from audio: timing errors on held-out tabs",
    )
    ax.legend()
    return save(fig, out / "fig_timing_errors.png")


CROSS_PAIRS = [
    ("audio", "joints"),
    ("image", "joints"),
    ("audio", "image"),
    ("image", "audio"),
    ("joints", "audio"),
    ("joints", "image"),
]


def fig_lstm_vs_bilstm(out: Path, result: dict[str, Any]) -> str | None:
    by_model = result.get("by_model", {})
    if len(by_model) < 2:
        return None
    plt = _plt()
    labels = list(by_model)
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    width = 0.8 / len(labels)
    x = np.arange(len(CROSS_PAIRS))
    for i, label in enumerate(labels):
        table = by_model[label]["reconstruction"]
        vals = [num(table.get(a, {}).get(b, {}).get("vs_mean", np.nan)) for a, b in CROSS_PAIRS]
        axes[0].bar(x + (i - (len(labels) - 1) / 2) * width, vals, width, label=label, color=f"C{i}")
    axes[0].axhline(1.0, color="black", lw=0.8, ls="--")
    axes[0].set_xticks(x, [f"{a}→{b}" for a, b in CROSS_PAIRS], rotation=20)
    axes[0].set(ylabel="MSE / training-mean MSE", title="cross-modal reconstruction (lower is better; 1: the mean)")
    axes[0].legend()
    methods = result.get("closed_loop", {}).get("audio", {}).get("methods", {})
    kinds = sorted({m.split("/", 1)[1] for m in methods})
    if kinds:
        x = np.arange(len(kinds))
        for i, label in enumerate(labels):
            vals = [methods.get(f"{label}/{k}", {}).get("heldout", {}).get("onset_f1_50ms", np.nan) for k in kinds]
            axes[1].bar(x + (i - (len(labels) - 1) / 2) * width, vals, width, label=label, color=f"C{i}")
        axes[1].set_xticks(x, kinds, rotation=15)
        axes[1].set_ylim(0, 1.05)
        axes[1].axhline(0.9, color="grey", ls=":", lw=0.8)
        axes[1].set(ylabel="onset F1 at 50 ms", title="closed loop from audio, held-out tabs")
        axes[1].legend()
    else:  # without the simulator: the offline decoding of the held-out recordings' audio
        dec = result.get("decoding", {})
        kinds = sorted({k.split("/", 2)[2] for k in dec if k.count("/") >= 2 and k.split("/")[1] == "audio"})
        if kinds:
            x = np.arange(len(kinds))
            for i, label in enumerate(labels):
                vals = [dec.get(f"{label}/audio/{k}", {}).get("onset_f1_50ms", np.nan) for k in kinds]
                axes[1].bar(x + (i - (len(labels) - 1) / 2) * width, vals, width, label=label, color=f"C{i}")
            axes[1].set_xticks(x, [k.replace(" (", "\n(") for k in kinds], fontsize=7)
            axes[1].set_ylim(0, 1.05)
            axes[1].set(ylabel="onset F1 at 50 ms", title="from audio without the simulator (closed loop not run)")
            axes[1].legend()
        else:
            axes[1].text(0.5, 0.5, "closed loop not run", ha="center", va="center", transform=axes[1].transAxes)
            axes[1].set_axis_off()
    fig.suptitle("LSTM vs BiLSTM", fontsize=11)
    fig.tight_layout()
    return save(fig, out / "fig_lstm_vs_bilstm.png")


def fig_reconstruction_matrix(out: Path, result: dict[str, Any]) -> str | None:
    table = result.get("reconstruction")
    if not table:
        return None
    plt = _plt()
    subsets = list(table)
    outputs = list(next(iter(table.values())))
    vs_mean = np.array([[num(table[s][m]["vs_mean"]) for m in outputs] for s in subsets])
    vs_nn = np.array([[num(table[s][m]["vs_nn"]) for m in outputs] for s in subsets])
    fig, ax = plt.subplots(figsize=(1.6 * len(outputs) + 3, 0.42 * len(subsets) + 1.5))
    im = ax.imshow(np.log2(np.clip(vs_mean, 1e-3, None)), cmap="RdYlGn_r", vmin=-4, vmax=4, aspect="auto")
    for i in range(len(subsets)):
        for j in range(len(outputs)):
            own = outputs[j] in subsets[i].split("+")
            ax.text(
                j,
                i,
                f"{vs_mean[i, j]:.2f}" + ("" if vs_nn[i, j] <= 1 else " NN") + (" (in)" if own else ""),
                ha="center",
                va="center",
                fontsize=7.5,
                color="black",
            )
    ax.set_xticks(range(len(outputs)), outputs)
    ax.set_yticks(range(len(subsets)), subsets)
    ax.set(
        xlabel="output modality",
        ylabel="input modalities",
        title="held-out MSE / training-mean MSE (green < 1); NN: nearest neighbour does better; (in): an input",
    )
    fig.colorbar(im, ax=ax, label="log2 ratio")
    return save(fig, out / "fig_reconstruction_matrix.png")


def fig_retrieval(out: Path, result: dict[str, Any]) -> str | None:
    r = result.get("retrieval")
    if not r:
        return None
    pairs = [k for k in r if "->" in k]
    if not pairs:
        return None
    plt = _plt()
    queries = sorted({k.split("->")[0] for k in pairs}, key=lambda m: list(MODALITY_LABEL).index(m))
    galleries = sorted({k.split("->")[1] for k in pairs}, key=lambda m: (m == "all", m))
    fig, axes = plt.subplots(1, 2, figsize=(10, 0.5 * len(queries) + 2.2))
    for ax, k in zip(axes, ("R@1", "R@5")):
        m = np.full((len(queries), len(galleries)), np.nan)
        for i, q in enumerate(queries):
            for j, g in enumerate(galleries):
                if f"{q}->{g}" in r:
                    m[i, j] = r[f"{q}->{g}"][k]
        ax.imshow(m, vmin=0, vmax=1, cmap="viridis", aspect="auto")
        for i in range(len(queries)):
            for j in range(len(galleries)):
                if np.isfinite(m[i, j]):
                    ax.text(
                        j, i, f"{m[i, j]:.2f}", ha="center", va="center", color="white" if m[i, j] < 0.6 else "black"
                    )
        ax.set_xticks(range(len(galleries)), galleries)
        ax.set_yticks(range(len(queries)), queries)
        ax.set(
            xlabel="gallery seen through",
            ylabel="query",
            title=f"{k} among {r['segments']} held-out segments (chance R@1 {r['chance_r1']:.3f})",
        )
    fig.tight_layout()
    return save(fig, out / "fig_retrieval.png")


def fig_closed_loop_roll(out: Path, material: dict[str, Any]) -> str | None:
    cases = material.get("cases", [])
    results = material.get("results", {})
    case = next((c for c in cases if c.kind == "heldout"), cases[0] if cases else None)
    if case is None:
        return None
    planned = [p for p in material["planned"] if p.case == case.name and p.input == "audio"]
    if not planned:
        return None
    plt = _plt()
    drums = sorted(
        set(case.reference.drum.tolist())
        | {d for p in planned if p.job.name in results for d in results[p.job.name].hits.drum.tolist()}
    )
    fig, axes = plt.subplots(len(planned), 1, figsize=(11, 1.2 * len(planned) + 1), sharex=True)
    axes = np.atleast_1d(axes)
    y = {d: i for i, d in enumerate(drums)}
    for ax, p in zip(axes, planned):
        ref = case.reference
        ax.scatter(
            ref.time_s, [y[d] for d in ref.drum], s=80, facecolors="none", edgecolors="black", lw=1.2, label="beat"
        )
        r = results.get(p.job.name)
        if r is not None and r.ok and len(r.hits):
            ax.scatter(r.hits.time_s, [y.get(d, -1) for d in r.hits.drum], s=18, color="C3", label="hit")
        ax.set_yticks(range(len(drums)), drums)
        ax.set_ylim(-0.7, len(drums) - 0.3)
        ax.set_ylabel(f"{p.model}/{p.method}", rotation=0, ha="right", va="center", fontsize=8)
        ax.grid(axis="x", alpha=0.2)
    axes[0].legend(loc="upper right", ncol=2)
    axes[-1].set_xlabel("time from the trial start (s)")
    fig.suptitle(f"Closed loop from audio, held-out tab '{case.title}': beats (circles) and hits (dots)", fontsize=11)
    fig.tight_layout()
    return save(fig, out / "fig_closed_loop_roll.png")


def fig_tip_heights(out: Path, result: dict[str, Any], material: dict[str, Any]) -> str | None:
    """Generated vs desired: over a held-out tab, each stick tip's height above the drum it is over (FK of the
    joints), as recorded by the planner (desired) and as the learned motion of each input played it in the
    simulator, with the tab's beats and the hits of that motion."""
    from ..motion.kinematics import Description
    from .decoders import strike_profile

    cases = material.get("cases", [])
    results = material.get("results", {})
    case = next((c for c in cases if c.kind == "heldout" and c.video_trial is not None), None)
    if case is None:
        return None
    cl = result.get("closed_loop", {})
    runs = []  # (label, joint times, joints, joint names, hits)
    trial = case.video_trial
    runs.append(
        (
            "recorded (desired)",
            (trial.frame_stamp_ns - trial.trial_start_ns) / NS,
            trial.joint_position,
            trial.joints,
            None,
        )
    )
    for input_name in ("audio", "video"):
        method = (cl.get(input_name, {}).get("learned_motion") or {}).get("method")
        p = next(
            (
                p
                for p in material.get("planned", [])
                if p.case == case.name and p.input == input_name and f"{p.model}/{p.method}" == method
            ),
            None,
        )
        r = results.get(p.job.name) if p is not None else None
        if r is not None and r.ok and r.joint_position is not None and len(r.joint_time_s) > 3:
            runs.append(
                (f"learned motion from {input_name} ({method})", r.joint_time_s, r.joint_position, trial.joints, r.hits)
            )
    if len(runs) < 2:
        return None
    desc = Description.find(tuple(trial.joints))
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(11, 5), sharex=True)
    for k, (label, t, q, names, hits) in enumerate(runs):
        profile = strike_profile(np.asarray(q), np.asarray(t), names, desc)
        for ax, side in zip(axes, ("left", "right")):
            h = np.where(np.isfinite(profile.height[side]), profile.height[side], np.nan) * 1e3
            ax.plot(profile.time_s, h, color=f"C{k}", lw=1.6 if k == 0 else 1.0, label=label)
            if hits is not None and len(hits):
                mine = hits.stick == side
                ax.scatter(hits.time_s[mine], np.full(int(mine.sum()), -6.0 - 3 * k), marker="v", s=22, color=f"C{k}")
    ref = case.reference
    for ax, side in zip(axes, ("left", "right")):
        mine = ref.stick == side
        for t_beat, drum in zip(ref.time_s[mine], ref.drum[mine]):
            ax.axvline(t_beat, color="black", alpha=0.25, lw=0.8)
            ax.text(
                t_beat,
                ax.get_ylim()[1] if np.isfinite(ax.get_ylim()[1]) else 0.0,
                drum,
                fontsize=7,
                ha="center",
                va="bottom",
            )
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_ylabel(f"{side} tip above\nits drum (mm)")
        ax.grid(alpha=0.2)
    axes[0].legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("time from the trial start (s)")
    fig.suptitle(
        f"Held-out tab '{case.title}': stick-tip heights, desired vs learned motion (lines: beats; "
        "triangles: that motion's hits)",
        fontsize=10,
    )
    fig.tight_layout()
    return save(fig, out / "fig_tip_heights.png")


def write_report(out: Path, result: dict[str, Any], held: Sequence[Any], material: dict[str, Any]) -> list[str]:
    """Every figure that the material allows; returns their file names."""
    names = [
        fig_reconstructions(out, held[0]),
        fig_joint_trajectories(out, held, material),
        fig_timing_errors(out, result),
        fig_lstm_vs_bilstm(out, result),
        fig_reconstruction_matrix(out, result),
        fig_retrieval(out, result),
        fig_closed_loop_roll(out, material),
        fig_tip_heights(out, result, material),
    ]
    return [n for n in names if n]


# ---------------------------------------------------------------- text


def _f(x: Any, digits: int = 3) -> str:
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def _cl_cells(
    held: dict[str, Any] | None, unseen: dict[str, Any] | None, family: dict[str, Any] | None = None
) -> list[str]:
    h, u, f = held or {}, unseen or {}, family or {}
    return [
        _f(h.get("onset_f1_50ms")),
        _f(h.get("onset_f1_20ms")),
        _f(h.get("right_drum_accuracy")),
        _f(h.get("mean_timing_error_ms"), 1),
        f"{h['beats']}/{h['hits']}" if h else "–",
        _f(u.get("onset_f1_50ms")),
        _f(u.get("onset_f1_20ms")),
        _f(f.get("onset_f1_50ms")),
    ]


def closed_loop_rows(result: dict[str, Any]) -> list[list[str]]:
    """One row per input and method: held-out tabs (F1s, right drum, timing, beats/hits), then the unseen tabs."""
    cl = result.get("closed_loop", {})
    rows = []
    for input_name in ("audio", "video"):
        section = cl.get(input_name, {})
        roles = {section.get(r, {}).get("method"): r for r in ROLE_NAMES}
        for method, v in sorted(section.get("methods", {}).items()):
            role = f" [{roles[method]}]" if method in roles else ""
            rows.append(
                [f"{input_name} → {method}{role}"]
                + _cl_cells(v.get("heldout"), v.get("unseen_tabs"), v.get("held_out_family"))
            )
    replay = cl.get("conversion_replay", {})
    if replay:
        rows.append(["recorded command → conversion (reference)"] + _cl_cells(replay.get("heldout"), None))
    oracle = cl.get("oracle_planner", {})
    if oracle:
        rows.append(
            ["planner playing the tab (reference)"]
            + _cl_cells(
                *(
                    oracle.get(k) if oracle.get(k, {}).get("beats") else None
                    for k in ("heldout", "unseen_tabs", "held_out_family")
                )
            )
        )
    return rows


DEC_HEADER = ["offline, held-out recordings", "F1@50ms", "F1@20ms", "right drum", "mean abs err (ms)", "beats/hits"]


def decoding_rows(result: dict[str, Any]) -> list[list[str]]:
    rows = []
    for k, s in result.get("decoding", {}).items():
        if k == "stand_in" or not isinstance(s, dict) or "onset_f1_50ms" not in s:
            continue
        rows.append(
            [
                k,
                _f(s["onset_f1_50ms"]),
                _f(s["onset_f1_20ms"]),
                _f(s["right_drum_accuracy"]),
                _f(s["mean_timing_error_ms"], 1),
                f"{s['beats']}/{s['hits']}",
            ]
        )
    return rows


def _plain_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(str(r[i]).replace("*", "")) for r in list(rows) + [header]) for i in range(len(header))]
    return ["  ".join(str(c).replace("*", "").ljust(w) for c, w in zip(r, widths)) for r in [header] + list(rows)]


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


ROLE_NAMES = ("learned_motion", "perception_planner")


def role_lines(cl: dict[str, Any], bold: str = "") -> list[str]:
    """One line per input and role: the method chosen on validation trials and its figures."""
    lines = []
    for input_name in ("audio", "video"):
        for role in ROLE_NAMES:
            r = cl.get(input_name, {}).get(role, {})
            if not r.get("method"):
                continue
            h, u, f = r.get("heldout", {}), r.get("unseen_tabs", {}), r.get("held_out_family", {})
            lines.append(
                f"{input_name} → {role} (`{r['method']}`, chosen by {r.get('chosen_by')}): F1@50ms held-out "
                f"{bold}{_f(h.get('onset_f1_50ms'))}{bold}, unseen tabs {bold}{_f(u.get('onset_f1_50ms'))}{bold}"
                f", held-out family {bold}{_f(f.get('onset_f1_50ms'))}{bold}; "
                f"F1@20ms {_f(h.get('onset_f1_20ms'))} / {_f(u.get('onset_f1_20ms'))} / "
                f"{_f(f.get('onset_f1_20ms'))}"
            )
    replay = cl.get("conversion_replay", {}).get("heldout")
    if replay:
        lines.append(
            f"recorded commands through the conversion: F1@50ms {_f(replay.get('onset_f1_50ms'))}, mean "
            f"|error| {_f(replay.get('mean_timing_error_ms'), 2)} ms"
        )
    return lines


CL_HEADER = [
    "closed loop",
    "F1@50ms",
    "F1@20ms",
    "right drum",
    "mean abs err (ms)",
    "beats/hits",
    "unseen F1@50ms",
    "unseen F1@20ms",
    "family F1@50ms",
]


def headline_table(result: dict[str, Any]) -> str:
    """The plain-text table printed at the end of a run."""
    cl = result.get("closed_loop", {})
    lines = ["", "drum_learning evaluation: headline", ""]
    if "skipped" in cl:
        lines.append(f"closed loop: skipped ({cl['skipped']})")
    else:
        lines += [line.replace("`", "").replace("→", "->") for line in role_lines(cl)]
        lines.append("")
        lines += _plain_table(CL_HEADER, closed_loop_rows(result))
    if decoding_rows(result):
        lines.append("")
        lines += _plain_table(DEC_HEADER, decoding_rows(result))
    table = result.get("reconstruction", {})
    if table:
        lines.append("")
        lines.append("reconstruction, held-out MSE / training-mean MSE (NN: nearest neighbour wins):")
        outputs = list(next(iter(table.values())))
        lines.append("  " + "input".ljust(28) + "".join(o.ljust(14) for o in outputs))
        for s, row in table.items():
            cells = [(f"{num(row[o]['vs_mean']):.3f}" + (" NN" if num(row[o]["vs_nn"]) > 1 else "")) for o in outputs]
            lines.append("  " + s.ljust(28) + "".join(c.ljust(14) for c in cells))
        worse = result.get("cross_modal_worse_than_mean", [])
        lines.append(f"cross-modal reconstructions worse than the training mean: {', '.join(worse) or 'none'}")
        for k, v in result.get("learned_motion_reconstruction", {}).items():
            lines.append(
                f"learned motion {k}: MSE {v['mse']:.3f}, x{num(v['vs_mean']):.2f} the training mean, "
                f"x{num(v['vs_nn']):.2f} nearest neighbour"
            )
    r = result.get("retrieval", {})
    pairs = [k for k in r if "->" in k and k.endswith("->all")]
    if pairs:
        lines.append(
            "retrieval (query -> all modalities): "
            + ", ".join(f"{k.split('->')[0]} R@1 {r[k]['R@1']:.2f} R@5 {r[k]['R@5']:.2f}" for k in pairs)
            + f" ({r['segments']} segments)"
        )
    return "\n".join(lines)


def videos_section(out: Path, trial_video: dict[str, Any] | None) -> list[str]:
    """Links to the videos in OUT (bag_to_video MP4s, H.264/AAC): the filmed closed-loop trial, and every other MP4
    there (the demo's recorded trial)."""
    lines: list[str] = []
    filmed = (trial_video or {}).get("file")
    if filmed and (out / filmed).is_file():
        lines.append(
            f"- [{filmed}]({filmed}): the closed-loop trial `{trial_video['trial']}`, its desired audio "
            f"(`{Path(trial_video['desired_wav']).name}`) on the left channel, the audio it played on the "
            "right"
        )
    elif trial_video and trial_video.get("error"):
        lines.append(f"- no video of the closed-loop trial `{trial_video['trial']}`: {trial_video['error'][:300]}")
    for mp4 in sorted(out.glob("*.mp4")):
        if mp4.name != filmed:
            lines.append(
                f"- [{mp4.name}]({mp4.name}): a recorded trial (`{mp4.with_suffix('.bag').name}`), its head "
                "camera and its audio"
            )
    return (
        [
            "## Videos",
            "",
            "Head-camera frames at their own rate, 8x, with the audio and a label per drum lit at "
            "each hit (`rosrun drum_audio bag_to_video`).",
            "",
        ]
        + lines
        + [""]
        if lines
        else []
    )


def write_markdown(out: Path, result: dict[str, Any], figures: Sequence[str]) -> None:
    cl = result.get("closed_loop", {})
    md: list[str] = ["# Evaluation report", ""]
    split = result.get("split", {})
    md += [
        f"Checkpoint `{result.get('checkpoint')}`, data {', '.join(f'`{d}`' for d in result.get('data', []))}: "
        f"{result['trials']['train']} training and {result['trials']['test']} held-out trial(s); held-out tabs: "
        f"{', '.join(split.get('test', []))}.",
        "",
    ]
    models = result.get("models", {})
    md += [
        "Models: "
        + "; ".join(
            f"**{k}** (epoch {v['epoch']}, {'+'.join(v['modalities'])}, "
            + (
                f"event network, {v['image_size']}x{v['image_size']} video"
                if v.get("kind") == "event_net" and v["modalities"] == ["image"]
                else "event network"
                if v.get("kind") == "event_net"
                else "BiLSTM"
                if v.get("bidirectional")
                else "LSTM"
            )
            + ")"
            for k, v in models.items()
        ),
        "",
    ]
    md += ["## Headline", ""]
    if "skipped" in cl:
        md += [f"The closed loop was not run: {cl['skipped']}.", ""]
    else:
        md += [f"- {line}" for line in role_lines(cl, "**")] + [""]
        md += [
            "Held-out tabs of the dataset (the first five columns), tabs never trained on (`--tabs`, the next "
            "two) and the held-out family (tabs of a kind the dataset never draws, the last). Each role's method "
            "(in brackets) is chosen on validation trials, never on these.",
            "",
            markdown_table(CL_HEADER, closed_loop_rows(result)),
            "",
        ]
        md += [
            "Methods: `network` the generated joint angles (smoothed, shifted by the network's lag, limited); "
            "`retrieval` the recorded joints of the nearest training windows in the learned space; "
            "`stroke_library` the beats decoded from the network's tactile output, played by the stroke library "
            "learned from the training recordings (their commands between consecutive hits, time-warped; "
            "nothing of the planner runs); "
            "`planner_tactile` / `planner_kinematics` beats decoded from the network's tactile output / from the "
            "stick-tip heights of its generated joints, played by the KDL planner. `events_image` / `events_audio` "
            "are the event networks (video or audio to per-frame drum contacts); their output is decoded and "
            "played as the autoencoder's tactile output is. A trial that could not be "
            "planned or run counts as one without hits.",
            "",
        ]
        cal = cl.get("calibration", {})
        if cal:
            md += [
                "Calibration on training trials: lag "
                + ", ".join(f"{k} {v:.0f} ms" for k, v in cal.get("lag_ms", {}).items())
                + "; decoder F1 on training trials "
                + ", ".join(f"{k} {v:.3f}" for k, v in cal.get("decoder_f1_on_training_trials", {}).items())
                + "."
                + "".join(
                    f" The {k} decoder: threshold {v['threshold']:.2f}, offset {v['offset_s'] * 1e3:.1f} ms, "
                    f"F1 {v['decoder_f1']:.3f} on its {v['fitted_on']}."
                    for k, v in cal.get("events", {}).items()
                ),
                "",
            ]
        failed = [t for t in cl.get("trials", []) if not t["ok"]]
        if failed:
            md += [
                f"{len(failed)} closed-loop trial(s) did not run: "
                + "; ".join(f"`{t['name']}`: {t['message'][:160]}" for t in failed[:12]),
                "",
            ]
    if decoding_rows(result):
        st = result["decoding"].get("stand_in", {})
        md += [
            "## Without the simulator",
            "",
            "On the held-out recordings, from their own audio or video alone: the beats each decoder reads off "
            "the network's outputs, and what a kinematic stand-in for the simulator strikes with each trajectory "
            "method (a strike where a stick tip's height over a drum has a minimum below "
            f"{_f(st.get('params', {}).get('threshold'), 3)} m; calibrated on recorded training motion, where it "
            f"scores F1 {_f(st.get('f1_on_recorded_training_motion'))}). The first row is the recorded motion "
            "itself through the stand-in: how far to trust it.",
            "",
        ]
        md += [markdown_table(DEC_HEADER, decoding_rows(result)), ""]
    table = result.get("reconstruction", {})
    if table:
        outputs = list(next(iter(table.values())))
        md += [
            "## Reconstruction",
            "",
            f"MSE in normalised units on the frames of {result.get('segment_frames')}-frame held-out segments; "
            "each cell: network MSE, then its ratio to the training-mean baseline and to nearest-neighbour "
            "retrieval (a training window found by the same inputs). Ratios below 1 favour the network.",
            "",
        ]
        rows = []
        for s, row in table.items():
            rows.append(
                [s]
                + [
                    f"{row[o]['mse']:.3f} (×mean {num(row[o]['vs_mean']):.2f}, ×NN {num(row[o]['vs_nn']):.2f})"
                    for o in outputs
                ]
            )
        md += [markdown_table(["inputs"] + outputs, rows), ""]
        worse = result.get("cross_modal_worse_than_mean", [])
        wins = result.get("nearest_neighbour_wins", [])
        md += [
            f"Cross-modal reconstructions that do not beat the training mean: {', '.join(worse) or 'none'}.",
            "",
            f"Where nearest neighbour beats the network (cross-modal): {', '.join(wins) or 'nowhere'}.",
            "",
        ]
        learned = result.get("learned_motion_reconstruction", {})
        if learned:
            md += [
                "The same joints made by the learned motion (an event network's beats from the held-out recording's "
                "own audio or video, played by the stroke library; the same segments and baselines):",
                "",
            ]
            md += [
                markdown_table(
                    ["learned motion", "joints MSE", "×mean", "×NN"],
                    [
                        [k, f"{v['mse']:.3f}", f"{num(v['vs_mean']):.2f}", f"{num(v['vs_nn']):.2f}"]
                        for k, v in learned.items()
                    ],
                ),
                "",
            ]
    r = result.get("retrieval", {})
    if r:
        pairs = [k for k in r if "->" in k]
        md += [
            "## Cross-modal retrieval",
            "",
            f"{r['segments']} held-out segments of {r['segment_frames']} frames; a query seen through one modality "
            f"is looked up among all of them seen through another (cosine of mean LSTM outputs); chance R@1 "
            f"{r['chance_r1']:.3f}.",
            "",
        ]
        md += [
            markdown_table(["query → gallery", "R@1", "R@5"], [[k, _f(r[k]["R@1"]), _f(r[k]["R@5"])] for k in pairs]),
            "",
        ]
    by_model = result.get("by_model", {})
    if len(by_model) > 1:
        md += ["## LSTM vs BiLSTM", ""]
        rows = []
        for a_, b_ in CROSS_PAIRS:
            rows.append(
                [f"{a_} → {b_}"]
                + [_f(by_model[m]["reconstruction"].get(a_, {}).get(b_, {}).get("vs_mean")) for m in by_model]
            )
        md += [markdown_table(["MSE / mean"] + list(by_model), rows), ""]
    md += videos_section(out, cl.get("trial_video"))
    if figures:
        md += ["## Figures", ""]
        for f in figures:
            md += [f"![{f}]({f})", ""]
    t = result.get("timings_s", {})
    if t:
        md += ["## Timings", "", ", ".join(f"{k} {v:.1f} s" for k, v in t.items()), ""]
    text = "\n".join(md)
    partial = out / "report.md.partial"
    partial.write_text(text)
    os.replace(partial, out / "report.md")
