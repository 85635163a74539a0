"""Checkpoints: the learner's weights with everything needed to trust them later.

A checkpoint carries its format number, the code version, the full training config, the
observation size, the layout of the actions it was trained on and the training progress. It is written atomically (temporary file in
the same folder, fsync, rename), so a run killed mid-write leaves the previous one intact.
Loading checks all of it and refuses a file that does not fit with a one-line
`CheckpointError` that says why and what to do.
"""
from __future__ import annotations

import io
import os
import pickle
import tempfile
import zipfile
from importlib import metadata
from pathlib import Path

import torch

from analysis.episodes import replace_atomic
from sumo_env.actions import ACTION_LAYOUT, ACTION_LAYOUTS
from sumo_env.env import SHIELD_OFF

FORMAT = 1
# Checkpoints written before the action layout was recorded were trained on this one: the
# route slots north, east, south and west have meant the same on grids all along.
LEGACY_ACTION_LAYOUT = ACTION_LAYOUT
# A checkpoint whose config lacks one of the shield's rules was trained before the rule
# existed, so without it (a rule not given would be the shield's default today).
LEGACY_SHIELD_RULES = SHIELD_OFF


class CheckpointError(ValueError):
    """A checkpoint that is missing, corrupt, or made for something else."""


def code_version() -> str:
    try:
        return metadata.version("agv-fleet")
    except metadata.PackageNotFoundError:
        return "unknown"


def action_layout(cfg: dict) -> str:
    """The layout of the actions a config trains on (its route actions; compass before the key existed)."""
    return ACTION_LAYOUTS.get(cfg.get("route_actions", "compass"), "unknown")


def save(path, *, cfg: dict, obs_size: int, learner_state: dict, progress: dict, policy_only: bool = False):
    """Write a checkpoint atomically. `policy_only` keeps just the acting weights (small
    files for deployment and the bundled demo); a full one can resume training."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {"format": FORMAT, "code_version": code_version(), "algo": cfg["algo"], "config": cfg,
               "obs_size": int(obs_size), "action_layout": action_layout(cfg), "progress": progress, "policy_only": policy_only,
               "learner": learner_state}
    buffer = io.BytesIO()
    torch.save(payload, buffer)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(buffer.getvalue())
            f.flush()
            os.fsync(f.fileno())
        replace_atomic(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


# The options that decide how long an observation is, and their defaults.
OBSERVATION_OPTIONS = (("safety", "none"), ("occupancy_patch", 0), ("junction_windows", False), ("exit_traffic", False),
                       ("leg_ahead", False), ("lane_ahead", False), ("exit_room", False),
                       ("junction_tie", False), ("fleet_density", False))


def observation_options(cfg: dict) -> str:
    """The observation options of a checkpoint's config, as `key=value` training keys."""
    def text(v):
        return str(v).lower() if isinstance(v, bool) else str(v)
    return ", ".join(f"{k}={text(cfg.get(k, default))}" for k, default in OBSERVATION_OPTIONS)


def load(path, *, obs_size: int | None = None, algo: str | None = None, need_full: bool = False) -> dict:
    """Read and check a checkpoint; every failure is a one-line CheckpointError."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist; give the path of a .pt file from runs/<name>/")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except (RuntimeError, EOFError, pickle.UnpicklingError, zipfile.BadZipFile, ValueError, OSError) as exc:
        raise CheckpointError(f"checkpoint {path} is truncated or corrupt ({type(exc).__name__}); "
                              "use an earlier checkpoint or retrain") from None
    if not isinstance(payload, dict) or "format" not in payload:
        raise CheckpointError(f"{path} is not a checkpoint of this project; give one written by agents.train")
    if payload["format"] != FORMAT:
        raise CheckpointError(f"checkpoint {path} has format {payload['format']}, this code reads format {FORMAT}; "
                              "retrain or use the code version that wrote it "
                              f"({payload.get('code_version', 'unknown')})")
    trained_on = payload.get("action_layout", LEGACY_ACTION_LAYOUT)
    expected = action_layout(payload.get("config") or {})
    if trained_on != expected:
        raise CheckpointError(f"checkpoint {path} was trained on actions laid out as {trained_on!r}, but this "
                              f"environment's actions are {expected!r}, so its action indices would mean other "
                              "turns; retrain on this code or use the code version that wrote it "
                              f"({payload.get('code_version', 'unknown')})")
    if algo is not None and payload["algo"] != algo:
        raise CheckpointError(f"checkpoint {path} holds a {payload['algo']} learner, not {algo}; "
                              f"use --algo {payload['algo']} or another checkpoint")
    if obs_size is not None and payload["obs_size"] != obs_size:
        raise CheckpointError(f"checkpoint {path} expects observations of {payload['obs_size']} values but this "
                              f"environment gives {obs_size}; use the observation options it was trained with "
                              f"({observation_options(payload.get('config') or {})}) or retrain")
    if isinstance(payload.get("config"), dict):
        payload["config"] = {**LEGACY_SHIELD_RULES, **payload["config"]}
    if need_full and payload.get("policy_only"):
        raise CheckpointError(f"checkpoint {path} holds only a policy and cannot resume training; "
                              "resume from runs/<name>/checkpoint.pt")
    return payload
