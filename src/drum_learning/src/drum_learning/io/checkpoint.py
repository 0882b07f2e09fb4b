"""Checkpoints that load with `torch.load(..., weights_only=True)`, so a checkpoint never runs code.

torch 1.13's weights-only unpickler accepts tensors, dicts, lists, strings, ints and bools but not Python floats,
so anything that is not the model's state dict (config, normaliser, optimizer state, loss history) is stored
as one JSON string whose tensors are replaced by references into a list of tensors:

    {"format": 1, "model": <state dict>, "tensors": [Tensor, ...], "tree_json": "<JSON>"}
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import torch

FORMAT = 1
_REF = "__tensor__"


class CheckpointError(Exception):
    pass


def pack(tree: Any) -> tuple[str, list[torch.Tensor]]:
    """(JSON text, tensors): tensors are taken out of a tree of dicts, lists, tuples and plain values."""
    tensors: list[torch.Tensor] = []

    def walk(x: Any) -> Any:
        if isinstance(x, torch.Tensor):
            tensors.append(x.detach().cpu())
            return {_REF: len(tensors) - 1}
        if isinstance(x, dict):
            if any(not isinstance(k, (str, int)) for k in x):
                raise TypeError(f"checkpoint dict keys must be str or int, got {list(x)}")
            # JSON keys are strings: remember the int ones (optimizer state is keyed by parameter index)
            return {"__dict__": [[k, walk(v)] for k, v in x.items()]}
        if isinstance(x, (list, tuple)):
            return [walk(v) for v in x]
        if x is None or isinstance(x, (str, bool, int, float)):
            return x
        raise TypeError(f"cannot store a {type(x).__name__} in a checkpoint")

    return json.dumps(walk(tree)), tensors


def unpack(text: str, tensors: list[torch.Tensor]) -> Any:
    def walk(x: Any) -> Any:
        if isinstance(x, dict):
            if _REF in x:
                return tensors[x[_REF]]
            return {k: walk(v) for k, v in x["__dict__"]}
        if isinstance(x, list):
            return [walk(v) for v in x]
        return x

    return walk(json.loads(text))


def save_checkpoint(path: Path, model_state: dict[str, torch.Tensor], tree: dict[str, Any]) -> None:
    """Writes path.partial, then renames it over path."""
    text, tensors = pack(tree)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    state = {k: v.detach().cpu() for k, v in model_state.items()}
    torch.save({"format": FORMAT, "model": state, "tensors": tensors, "tree_json": text}, partial)
    os.replace(partial, path)


def load_checkpoint(path: Path) -> tuple[dict[str, torch.Tensor], dict[str, Any]]:
    """(model state dict, tree) of a checkpoint written by save_checkpoint; CheckpointError naming the file."""
    try:
        raw = torch.load(Path(path), map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint") from None
    except Exception as err:  # unpickling errors come in many types
        raise CheckpointError(f"{path}: not a readable checkpoint ({type(err).__name__}: {err})") from None
    if not isinstance(raw, dict) or raw.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a drum_learning checkpoint of format {FORMAT}")
    return raw["model"], unpack(raw["tree_json"], raw["tensors"])
