"""`make net-edit LAYOUT=paper`: open netedit on the network the next run uses.

A network-backed layout (`network: file.net.xml`) is its network file: netedit opens that
file itself, and what is saved there is what the next run builds from (the build cache
follows the file's content). A grid layout's network is made from the layout each time
it changes, so edits saved to networks/built/ do not last; eject it first
(`python -m networks.eject paper`) to keep editing by hand. Netedit needs a display.
"""
from __future__ import annotations

import os
import subprocess
import sys

from networks.build import build_network, sumo_binary
from networks.layout import LayoutError


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or argv[0] in ("-h", "--help"):
        print("usage: python -m networks.edit LAYOUT   (a bundled name or a .yaml file)", file=sys.stderr)
        return 2
    try:
        built = build_network(argv[0])
    except LayoutError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    lay = built.layout
    net_file = lay.network or str(built.net_file)
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        print(f"error: netedit needs a display and none is set (DISPLAY is empty); run this on a "
              f"desktop, or open {net_file} with netedit elsewhere", file=sys.stderr)
        return 2
    if lay.is_grid:
        print(f"note: {lay.name} is a grid layout, rebuilt from {lay.source} when it changes; to keep "
              f"edits, run python -m networks.eject {argv[0]} and edit the layout it writes", file=sys.stderr)
    cmd = [sumo_binary("netedit"), "--sumo-net-file", net_file, "--additional-files", str(built.additional_file)]
    return subprocess.call(cmd)


if __name__ == "__main__":
    sys.exit(main())
