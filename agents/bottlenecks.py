"""Where a floor saturates: python -m agents.bottlenecks [--layout L] [--robots N]

Runs the tracking controller (`--controller tracking-balanced`: tracking that spreads
equally short ways by the exits' traffic) under the shield (one robot in a junction at a
time) for `--episodes` episodes and prints the junctions held the longest share of the time, with
their grants an hour and the seconds a grant lasts, and each station's services an hour and
the share of its orders delivered (agents/studies/bottlenecks.py). A junction held most of
the time is the queue that caps the floor: add an aisle around it, move a station, or run
fewer robots. `--lifelong` runs shifts of `--shift` s instead of one task per robot;
`--csv DIR` writes the three tables there as CSV.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path

import sumo_env
from agents.controllers.rules import BalancedTrackingController, TrackingController
from agents.studies.bottlenecks import run
from agents.studies.jobs import whole_number
from agents.training.seeds import SPARE_VALIDATION_SEED_BASE, TEST_SEED_BASE
from analysis.episodes import write_csv_atomic
from networks.cli import ArgumentParser, DefaultsHelpFormatter
from networks.layout import LayoutError
from sumo_env import ConfigError, SimulationError
from sumo_env.admission import ADMISSION_RADIUS
from sumo_env.env import SHIELD_DEFAULTS, ZONE_ORDERS, shield_rules_text

MAX_SHIFT_S = 86400.0
TABLES = ("junctions", "stations", "episodes")
COLUMNS = """columns:
  episodes   success (share of robots delivered) or, in a shift, deliveries_per_h;
             collisions; gridlocked: robots stranded in a gridlock (a minute or more in a
             cycle of waits, sumo_env/gridlock.py); zone_wait_s and idle_s, per robot
             (mean); duration_s. One task per robot only: success_bound, the most any
             order of the junctions' queues could deliver with the ways the robots drove
             (one robot in a junction at a time, each crossing holding it at least from a
             standstill at its stop line until its rear has left, in whole steps; per
             junction, in deadline order, what cannot pass in time is late), and
             bound_junction, the junction that sets it (empty: none need make anyone late)
  junctions  grants_per_h: grants an hour; held_share: share of the time held (1: never
             free); s_per_grant: seconds from a grant until the holder's rear has left
             (held_share = grants_per_h x s_per_grant / 3600); robot_wait_s: robot-seconds
             robots waited for it, summed over robots, per episode; longest_wait_s;
             free_waiting_share: share of the time it stood free while a robot waited at
             it (for room on the aisle it turns into, or behind one that did): spill-back
             from the aisles beyond it, not its own traffic
  stations   orders over all episodes; services_per_h: loads (pick-up) or unloads (drop-off)
             an hour; serving_per_h: the same from its first service to its last;
             delivered_share: of its orders, those delivered (in a shift: by its end; empty
             for a station without orders). One task per robot only: missed_at_pickup and
             missed_after_pickup: its missed orders that lost their time at the pick-up
             (loaded too late to make the deadline at full speed, or never) or after it;
             missed_in_load_order: the orders that would still be loaded too late (or
             never) had its loads, at the instants they happened, gone in deadline order
             (below missed_at_pickup: the order it served them in lost the difference; near
             it: how fast it served did);
             entry_schedule_late (exit_schedule_late, pick-ups): robots left late by a
             schedule passing one robot at a time onto (off) the station's aisle at that
             junction's s_per_grant, in deadline order, from the earliest each could get
             there alone; 0: that junction alone could have passed every order in time;
             at_once: robots it loads or unloads at once while it serves anyone;
             starved_share: of the time it had work in reach (a robot served there, or
             one bound for it standing on its aisle), the share it served nobody (robots
             queued behind a served one waiting to leave cannot start their dwell);
             arrived_turning_round: of the robots bound for it that drove onto its aisle,
             the share that turned round at its entry junction to do so (they crossed its
             other junction first, past the robots leaving it); left_turning_round
             (pick-ups): of the loaded robots that drove off its aisle, the share that
             turned round at its exit junction (aisles.no_turnarounds forbids either)"""


class HelpFormatter(DefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown (not an unset one's), and the column glossary as written."""


def shift_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and 0 < value <= MAX_SHIFT_S):
        raise argparse.ArgumentTypeError(f"--shift {text!r} must be a number of seconds above 0 and at most "
                                         f"{MAX_SHIFT_S:.0f} (a day)")
    return value


def csv_problem(folder: Path) -> str | None:
    """Why the tables could not be written to `folder`, found before anything runs (None: they can)."""
    if folder.exists() and not folder.is_dir():
        return f"--csv {folder} is a file, not a folder; give a folder"
    for name in TABLES:
        if (folder / f"{name}.csv").is_dir():
            return f"--csv {folder}: {name}.csv there is a folder; remove it or give another folder"
    parent = folder
    while not parent.exists():
        parent = parent.parent
    try:   # a folder made and removed again: whether this one can be made there
        os.rmdir(tempfile.mkdtemp(prefix=".bottlenecks-", dir=parent))
    except OSError as exc:
        return f"--csv {folder} cannot be made in {parent} ({exc.strerror or exc}); give another folder"
    return None


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.bottlenecks", description=__doc__.split("\n")[0], epilog=COLUMNS,
                       formatter_class=HelpFormatter)
    p.add_argument("--layout", default="paper", help="bundled layout name or layout file")
    p.add_argument("--robots", type=whole_number("--robots"), default=40, help="robots on the floor")
    p.add_argument("--episodes", type=whole_number("--episodes"), default=3, help="episodes (or shifts) to run")
    p.add_argument("--obstacles", choices=("fixed", "random"), default="fixed",
                   help="the layout's obstacles, or as many placed at random each episode")
    p.add_argument("--lifelong", action="store_true", help="shifts with a stream of orders instead of one task each")
    p.add_argument("--shift", type=shift_seconds, help="length of a lifelong shift in s, at most a day (1800 when not given)")
    p.add_argument("--seeds", choices=("validation", "test"), default="validation",
                   help="validation seeds (for choosing a layout) or the test seeds the studies report on")
    p.add_argument("--first-seed", type=whole_number("--first-seed", minimum=0),
                   help="the first episode's seed, to look into one episode of a study (default: the first of --seeds)")
    p.add_argument("--top", type=whole_number("--top"), default=10, help="junctions listed and written")
    p.add_argument("--by", choices=("held_share", "robot_wait_s", "free_waiting_share"), default="held_share",
                   help="what the junctions are ranked by: the share of the time held, the waiting, or the "
                        "share of the time it stood free while robots waited at it (spill-back)")
    p.add_argument("--admission", type=whole_number("--admission", minimum=0), default=0,
                   help="the shield's station admission: at most this many robots bound for a station "
                        f"within {ADMISSION_RADIUS:.0f} m of it, the others wait (0: off)")
    p.add_argument("--zone-order", choices=ZONE_ORDERS, default=SHIELD_DEFAULTS["zone_order"],
                   help="the shield's queue at a junction: first come, first served, or least slack "
                        "(the robot nearest to missing its deadline) first")
    p.add_argument("--station-lanes", action=argparse.BooleanOptionalAction, default=SHIELD_DEFAULTS["station_lanes"],
                   help="the shield keeps robots not on their way to dock out of the stations' lane (lane 0), or not")
    p.add_argument("--exit-first", action=argparse.BooleanOptionalAction, default=SHIELD_DEFAULTS["exit_first"],
                   help="the shield lets a robot just served at a station go first at the junction at its aisle's "
                        "end, or not")
    p.add_argument("--station-entry", action=argparse.BooleanOptionalAction, default=SHIELD_DEFAULTS["station_entry"],
                   help="the shield makes each station's entry a zone: one robot docks through it at a time, "
                        "into a free bay (or not)")
    p.add_argument("--lane-room", action=argparse.BooleanOptionalAction, default=SHIELD_DEFAULTS["lane_room"],
                   help="the shield grants a junction when the lane of the exit a robot crosses into has room "
                        "for it, or only when the whole aisle has")
    p.add_argument("--keep-off-stations", action=argparse.BooleanOptionalAction,
                   default=SHIELD_DEFAULTS["keep_off_stations"],
                   help="the shield keeps robots' ways off the junctions of the stations they are not bound for "
                        "(a way through one counts half an aisle longer), or not")
    p.add_argument("--arrive-by-entry", action=argparse.BooleanOptionalAction,
                   default=SHIELD_DEFAULTS["arrive_by_entry"],
                   help="the shield keeps robots bound for a pick-up off its exit junction (a way through it "
                        "counts half an aisle longer), so they come onto its aisle by the entry, or not")
    p.add_argument("--release", type=whole_number("--release", minimum=0), default=0,
                   help="one task per robot: at most this many robots bound for each pick-up set off at once, "
                        "the others wait parked where they start and set off in the order their orders are due "
                        "(0: all at once)")
    p.add_argument("--controller", choices=("tracking", "tracking-balanced"), default="tracking",
                   help="tracking (each robot on its shortest way, ties in a fixed order), or tracking "
                        "that takes the least full of equally short exits")
    p.add_argument("--csv", help="folder to write junctions.csv, stations.csv and episodes.csv to")
    args = p.parse_args(argv)
    if args.shift is not None and not args.lifelong:
        p.error("--shift is the length of a lifelong shift; add --lifelong or drop --shift")
    if args.release and args.lifelong:
        p.error("--release holds back robots with one task each; drop it for a lifelong shift")
    if args.csv and (problem := csv_problem(Path(args.csv))):
        print(f"error: {problem}", file=sys.stderr)
        return 2
    shift = args.shift or 1800.0
    options = dict(lifelong=True, max_time=shift) if args.lifelong else {}
    if args.controller == "tracking-balanced":
        options.update(BalancedTrackingController.env_options)
    try:
        env = sumo_env.parallel_env(layout=args.layout, num_robots=args.robots, seed=0, safety="shield",
                                    obstacles=args.obstacles, station_admission=args.admission,
                                    zone_order=args.zone_order, station_lanes=args.station_lanes,
                                    exit_first=args.exit_first, station_entry=args.station_entry,
                                    lane_room=args.lane_room, keep_off_stations=args.keep_off_stations,
                                    arrive_by_entry=args.arrive_by_entry,
                                    release_limit=args.release, **options)
    except (ConfigError, LayoutError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    base = SPARE_VALIDATION_SEED_BASE if args.seeds == "validation" else TEST_SEED_BASE
    if args.first_seed is not None:
        base = args.first_seed
    controller = BalancedTrackingController(env) if args.controller == "tracking-balanced" else TrackingController()
    try:
        tables = run(env, range(base, base + args.episodes), args.top, args.by, controller)
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        env.close()
    episodes = f"{args.episodes} {args.seeds} episode{'s' if args.episodes > 1 else ''}"
    if args.first_seed is not None:
        episodes = f"{args.episodes} episode{'s' if args.episodes > 1 else ''} from seed {args.first_seed}"
    what = f"{shift:.0f}-s shifts" if args.lifelong else "one task per robot"
    try:
        admission = f" with station admission {args.admission}" if args.admission else ""
        admission += shield_rules_text({key: getattr(args, key) for key in SHIELD_DEFAULTS})
        admission += f", {args.release} robots a pick-up set off at once in deadline order" if args.release else ""
        who = "balanced tracking" if args.controller == "tracking-balanced" else "tracking"
        print(f"{env.layout.name}: {args.robots} robots, {episodes}, {what}, {who} under the shield{admission}")
        print(tables["episodes"].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        print(f"\njunctions by {args.by}, the top {args.top}:")
        print(tables["junctions"].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        print("\nstations:")
        print(tables["stations"].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        sys.stdout.flush()
    except BrokenPipeError:   # the reader (head, less) has gone: no traceback
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    if args.csv:
        try:
            settings = dict(layout=env.layout.name, robots=args.robots, obstacles=args.obstacles,
                            lifelong=args.lifelong, shift_s=shift if args.lifelong else float("nan"),
                            seeds=args.seeds if args.first_seed is None else f"from {args.first_seed}",
                            station_admission=args.admission, zone_order=args.zone_order,
                            station_lanes=args.station_lanes, exit_first=args.exit_first,
                            station_entry=args.station_entry, lane_room=args.lane_room,
                            keep_off_stations=args.keep_off_stations, arrive_by_entry=args.arrive_by_entry,
                            release_limit=args.release,
                            controller=args.controller)
            for name in TABLES:   # each row says how its episodes ran
                write_csv_atomic(tables[name].assign(**settings), Path(args.csv) / f"{name}.csv")
        except OSError as exc:
            print(f"error: could not write the tables to {args.csv} ({exc.strerror or exc}); give another folder",
                  file=sys.stderr)
            return 1
        print(f"\nwrote {args.csv}/junctions.csv, stations.csv and episodes.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
