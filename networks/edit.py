"""`make net-edit LAYOUT=paper`: open netedit on a layout's built network and stations.

Netedit needs a display. Edits saved from netedit change networks/built/<name>.net.xml,
which is rebuilt from the layout whenever the layout file changes: change the layout to
keep a change for good.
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
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        print(f"error: netedit needs a display and none is set (DISPLAY is empty); run this on a "
              f"desktop, or open {built.net_file} with netedit elsewhere", file=sys.stderr)
        return 2
    cmd = [sumo_binary("netedit"), "--sumo-net-file", str(built.net_file),
           "--additional-files", str(built.additional_file)]
    return subprocess.call(cmd)


if __name__ == "__main__":
    sys.exit(main())
