"""Floors drawn at random from the layout format, for measuring on floors no training saw:
the shield study's random floors (`agents.shield`) and `agents.evaluate --floors random`.

A floor is drawn from a numpy Generator, so a seed names it: the same seed gives the same
layout file, byte for byte. Drawn floors are grids of 3-5 x 3-5 junctions, 14 or 20 m
apart, with 1 to 3 lanes each way, up to two aisles removed, one or two pick-up and
drop-off stations, one named start place and extra start places every 3 m. Some draws
cannot be built (an aisle removed next to a station can cut the floor in pieces); the
layout check refuses those and the caller draws again.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml


def random_layout(rng: np.random.Generator, name: str, folder: Path) -> str:
    """Draw one floor from `rng` and write it to folder/<name>.yaml; returns its path.
    The layout check may still refuse it (cut in pieces)."""
    cols, rows = int(rng.integers(3, 6)), int(rng.integers(3, 6))
    aisles = [((c, r), (c + 1, r)) for c in range(cols - 1) for r in range(rows)]
    aisles += [((c, r), (c, r + 1)) for c in range(cols) for r in range(rows - 1)]
    picks = rng.permutation(len(aisles))
    as_list = lambda a: [list(a[0]), list(a[1])]
    fields = {
        "name": name, "description": f"random test floor {name}",
        "grid": {"columns": cols, "rows": rows, "spacing": float(rng.choice([14.0, 20.0]))},
        "aisles": {"lanes": int(rng.integers(1, 4)), "lane_width": 1.0, "speed": 1.0,
                   "removed": [as_list(aisles[p]) for p in picks[5:5 + int(rng.integers(0, 3))]]},
        "pickups": {f"K{j + 1}": as_list(aisles[picks[j]]) for j in range(int(rng.integers(1, 3)))},
        "dropoffs": {f"M{j + 1}": as_list(aisles[picks[2 + j]]) for j in range(int(rng.integers(1, 3)))},
        "robots": {"A": as_list(aisles[picks[4]])},
        "extra_starts": {"spacing": 3.0},
        "stations": {"length": 4.0, "load_time": 2.0, "unload_time": 2.0},
    }
    path = Path(folder) / f"{name}.yaml"
    path.write_text(yaml.safe_dump(fields, sort_keys=False))
    return str(path)
