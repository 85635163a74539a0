"""Turn a grid layout into a network-backed one, to go on editing its floor in netedit.

    python -m networks.eject paper                  # networks/layouts/paper-edit.yaml
                                                    # + networks/layouts/paper-edit/paper-edit.net.xml
    python -m networks.eject paper --out myfloors --name hall3

The grid's built network is copied as it is and a layout is written that places the same
stations, obstacles, start places and slow zones on its edges by id, so the new layout
runs the same floor. From then on the network file is the floor: what netedit saves there
(`make net-edit LAYOUT=paper-edit`) is what the next run uses. Nothing is overwritten:
an existing target is refused, and the two files appear together or not at all.
"""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

import yaml

from networks.build import build_network
from networks.cli import ArgumentParser
from networks.layout import LAYOUT_DIR, Layout, LayoutError, edge_id, load_layout


def ejected_data(lay: Layout, network: str) -> dict:
    """The network-backed layout of a grid layout, as YAML data."""
    zone_edges = {}
    for zone in lay.zones:
        inside = [a for a in lay.aisles() if zone.contains(a[0]) and zone.contains(a[1])]
        zone_edges[zone.name] = {"edges": sorted(edge_id(d) for a in inside for d in (a, a[::-1])),
                                 "speed": zone.speed}
    rb = lay.robot
    data = {
        "name": None,
        "description": f"{lay.description or lay.name}, ejected from the grid layout {lay.name} to edit in netedit",
        "network": network,
        "pickups": {k: edge_id(a) for k, a in lay.pickups.items()},
        "dropoffs": {k: edge_id(a) for k, a in lay.dropoffs.items()},
        "obstacles": {k: edge_id(a) for k, a in lay.obstacles.items()},
        "robots": {k: edge_id(a) for k, a in lay.robots.items()},
        "stations": {"length": lay.station_length, "load_time": lay.load_time, "unload_time": lay.unload_time},
        "robot": {k: getattr(rb, k) for k in rb.__dataclass_fields__},
    }
    if lay.extra_start_spacing is not None:
        data["extra_starts"] = {"spacing": lay.extra_start_spacing}
    if zone_edges:
        data["zones"] = zone_edges
    return data


def eject(layout: str, out_dir: Path, name: str | None = None) -> Path:
    """Write <out_dir>/<name>.yaml and <out_dir>/<name>/<name>.net.xml; the yaml's path."""
    lay = load_layout(layout)
    if not lay.is_grid:
        raise LayoutError(f"{lay.source} is network-backed already; edit its network "
                          f"{lay.network} (make net-edit LAYOUT={layout})")
    name = name or f"{lay.name}-edit"
    if not name.replace("_", "").replace("-", "").isalnum():
        raise LayoutError(f"--name {name!r} must be letters, digits, '-' or '_'; choose another")
    target, folder = out_dir / f"{name}.yaml", out_dir / name
    for p in (target, folder):
        if p.exists():
            raise LayoutError(f"{p} exists already; remove it or choose another --name or --out")
    built = build_network(lay)
    data = ejected_data(lay, f"{name}/{name}.net.xml")
    data["name"] = name
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=f".{name}-") as tmp:
        tmp = Path(tmp)
        (tmp / name).mkdir()
        shutil.copyfile(built.net_file, tmp / name / f"{name}.net.xml")
        (tmp / f"{name}.yaml").write_text(
            f"# Ejected from {Path(lay.source).name}: the floor is now {name}/{name}.net.xml; edit it in netedit.\n"
            + yaml.safe_dump(data, sort_keys=False))
        load_layout(tmp / f"{name}.yaml")          # what is written must load
        os.replace(tmp / name, folder)
        os.replace(tmp / f"{name}.yaml", target)   # the layout last: it names the network
    return target


def main(argv=None) -> int:
    parser = ArgumentParser(prog="python -m networks.eject", description=__doc__.split("\n")[0])
    parser.add_argument("layout", help="a bundled grid layout name or a .yaml file")
    parser.add_argument("--out", type=Path, default=LAYOUT_DIR, help="folder to write to (default: the bundled layouts)")
    parser.add_argument("--name", help="name of the new layout (default: <layout>-edit)")
    args = parser.parse_args(argv)
    try:
        path = eject(args.layout, args.out, args.name)
    except LayoutError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path} and its network {path.with_suffix('')}/; edit it with make net-edit LAYOUT={path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
