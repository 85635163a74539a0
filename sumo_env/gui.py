"""sumo-gui worth watching (render_mode="human"): a view settings file built beside the
network that fits the whole floor into a large window on a white background, robots drawn
four times their size, and each robot coloured by its task phase, as in the GIFs of
`make animate` (sumo_env.render.PHASE_COLOURS); parked obstacles are red."""
from __future__ import annotations

from pathlib import Path

from matplotlib.colors import to_rgba

from sumo_env.render import PHASE_COLOURS

WINDOW = (1280, 1024)   # px, sumo-gui's window
OBSTACLE_COLOUR = (214, 39, 40, 255)


def settings_file(floor) -> Path:
    """networks/built/<name>.view.xml: the viewport on the floor's centre, the whole floor in
    view, robots exaggerated so a fleet is visible at this zoom (written when missing or
    older than the network)."""
    net = Path(floor.built.net_file)
    path = net.with_name(net.name.replace(".net.xml", ".view.xml"))
    if path.exists() and path.stat().st_mtime >= net.stat().st_mtime:
        return path
    (x0, y0), (x1, y1) = floor.bounds
    path.write_text(
        "<viewsettings>\n"
        f'  <viewport zoom="90" x="{(x0 + x1) / 2:.2f}" y="{(y0 + y1) / 2:.2f}"/>\n'
        '  <delay value="20"/>\n'
        '  <scheme name="agv-fleet">\n'
        '    <background backgroundColor="white" showGrid="0"/>\n'
        '    <vehicles vehicleMode="0" vehicleQuality="2" vehicle_minSize="1.00" vehicle_exaggeration="4.00"/>\n'
        "  </scheme>\n"
        "</viewsettings>\n")
    return path


def gui_args(floor) -> list[str]:
    """What sumo-gui is started with beside the simulation's own options."""
    return ["--gui-settings-file", str(settings_file(floor)), "--window-size", f"{WINDOW[0]},{WINDOW[1]}",
            "--start", "--quit-on-end"]


def phase_colour(phase: str) -> tuple:
    return tuple(int(round(255 * c)) for c in to_rgba(PHASE_COLOURS.get(phase, "black")))


class PhaseColours:
    """Colours each robot by its phase, calling SUMO only when a robot's phase changes."""

    def __init__(self):
        self.shown: dict[str, str] = {}

    def update(self, sumo, robots, live):
        for i in live:
            r = robots[i]
            if self.shown.get(r.name) != r.phase:
                sumo.vehicle.setColor(r.name, phase_colour(r.phase))
                self.shown[r.name] = r.phase
