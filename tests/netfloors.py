"""Floors that are not grids, for the tests: networks made by SUMO's netgenerate (--rand,
--spider) or netconvert from plain XML, with stations placed on their edges by id."""
from __future__ import annotations

import subprocess
from pathlib import Path

import sumolib
import yaml

from networks.build import sumo_binary

GENERATORS = {
    # a random floor: 12 junctions 20-40 m apart, at most 4 exits each
    "rand": ["--rand", "--rand.iterations", "14", "--rand.min-distance", "20", "--rand.max-distance", "40",
             "--rand.neighbor-dist5", "0", "--rand.neighbor-dist6", "0", "--seed", "7"],
    # a spider web: 4 arms, 2 rings 25 m apart (ring aisles are diagonal chords)
    "spider": ["--spider", "--spider.arm-number", "4", "--spider.circle-number", "2",
               "--spider.space-radius", "25"],
}


def netgenerate(kind: str, out: Path, extra: list[str] = ()) -> Path:
    """A network from netgenerate, with speeds for robots and no traffic lights."""
    cmd = [sumo_binary("netgenerate"), *GENERATORS[kind], *extra, "--default.speed", "1.0",
           "--default-junction-type", "priority", "--no-warnings", "-o", str(out)]
    subprocess.run(cmd, check=True, capture_output=True)
    return out


def place(net_file: Path, layout_file: Path, stations: int = 2, starts: int = 2, station_length: float = 6.0,
          **changes) -> Path:
    """A layout on the network: K and M stations and named starts on its longest edges
    (distinct ones), extra starts every 4 m; `changes` override keys of the layout."""
    net = sumolib.net.readNet(str(net_file))
    edges = sorted(net.getEdges(), key=lambda e: (-round(e.getLength(), 1), e.getID()))
    ids = [e.getID() for e in edges]
    data = {
        "name": layout_file.stem,
        "network": Path(net_file).name if Path(net_file).parent == layout_file.parent else str(net_file),
        "pickups": {f"K{k + 1}": ids[k] for k in range(stations)},
        "dropoffs": {f"M{k + 1}": ids[stations + k] for k in range(stations)},
        "robots": {chr(ord("A") + k): ids[2 * stations + k] for k in range(starts)},
        "extra_starts": {"spacing": 4.0},
        "stations": {"length": station_length, "load_time": 2.0, "unload_time": 2.0},
    }
    data.update(changes)
    layout_file.write_text(yaml.safe_dump(data, sort_keys=False))
    return layout_file
