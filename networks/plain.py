"""Make a floor's SUMO network from plain XML with SUMO's netconvert, as a plant engineer
would from a drawing: nodes (junctions, m), edges (aisles) and, optionally, connections.

    python -m networks.plain networks/layouts/plant/plant     # plant.nod.xml + plant.edg.xml
                                                              # [+ plant.con.xml] -> plant.net.xml

The junction options are the grid builds' (networks/build.py): junctions sized for robots
that turn on the spot, a turn round wherever netconvert can make one, aisles open to the
robots' vehicle class at 1 m/s unless an edge says otherwise. The network written is an
ordinary SUMO network, to be opened and edited in netedit (`make net-edit LAYOUT=...`).
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from networks.build import JUNCTION_RADIUS, ROBOT_VCLASS, sumo_binary
from networks.cli import ArgumentParser


def convert(stem: Path, lane_width: float = 1.0) -> Path:
    """<stem>.net.xml from <stem>.nod.xml, <stem>.edg.xml and <stem>.con.xml if present;
    written atomically. Raises ValueError with netconvert's first error line."""
    stem = Path(stem)
    nodes, edges, cons = (stem.with_name(stem.name + ext) for ext in (".nod.xml", ".edg.xml", ".con.xml"))
    for f in (nodes, edges):
        if not f.is_file():
            raise ValueError(f"{f} does not exist; give the stem of .nod.xml and .edg.xml files")
    out = stem.with_name(stem.name + ".net.xml")
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".tmp")
    os.close(fd)
    os.chmod(tmp, 0o644)  # an ordinary file of the repository, not a private temporary one
    cmd = [sumo_binary("netconvert"), "--node-files", str(nodes), "--edge-files", str(edges),
           *(["--connection-files", str(cons)] if cons.is_file() else []),
           "--output-file", tmp, "--offset.disable-normalization", "true",
           "--default.junctions.radius", str(JUNCTION_RADIUS), "--junctions.corner-detail", "0",
           "--default.speed", "1.0", "--default.lanewidth", str(lane_width), "--default.allow", ROBOT_VCLASS,
           "--no-warnings", "true"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        os.unlink(tmp)
        first = (proc.stderr.strip().splitlines() or ["no output"])[0]
        raise ValueError(f"netconvert failed on {stem}: {first}")
    os.replace(tmp, out)
    return out


def main(argv=None) -> int:
    parser = ArgumentParser(prog="python -m networks.plain", description=__doc__.split("\n")[0])
    parser.add_argument("stem", help="path without the .nod.xml / .edg.xml ending")
    parser.add_argument("--lane-width", type=float, default=1.0, help="m (default 1.0)")
    args = parser.parse_args(argv)
    try:
        out = convert(Path(args.stem), args.lane_width)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
