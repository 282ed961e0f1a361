"""``auranav run``: run a scenario (the fleet on the Assembly Line) and report how it went."""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from auranav.errors import InputError, UsageError
from auranav.scenario.recorder import RECORDING_SUFFIXES
from auranav.schemas.preset import is_preset_file, load_preset_file, parse_preset

VIDEO_PERIOD_S = 0.5
"""Simulated seconds between video frames."""


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``run`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "run",
        help="run a scenario: robots doing transport orders on the Assembly Line",
        description="Run a scenario (a built-in name or a YAML file) with the whole stack on the "
        "simulator and print a summary: every order's outcome and cross-track error, "
        "collisions, minimum separation, queue waits, overtakes, real-time factor.",
    )
    p.add_argument(
        "scenario",
        nargs="?",
        default="default",
        help="built-in scenario (default, thesis_lap, thesis_stock, route_lap, route_stock) or a "
        "YAML file",
    )
    p.add_argument("--robots", type=int, metavar="N", help="robots amiro1..N with generated orders")
    p.add_argument("--seed", type=int, metavar="S", help="override the scenario's seed")
    p.add_argument(
        "--preset",
        metavar="NAME|FILE",
        help="schema preset: default, thesis, or a preset file {name, overrides} (.yaml)",
    )
    p.add_argument("--video", metavar="FILE", help="write a video (.gif or .mp4)")
    p.add_argument("--video-fps", type=float, default=20.0, metavar="FPS", help="video frame rate")
    p.add_argument("--video-width", type=int, default=640, metavar="PX", help="video width")
    p.add_argument(
        "--log",
        metavar="DIR",
        help="write tracking.csv and events.json (collisions, orders, parking, wait-for) to DIR",
    )
    p.add_argument(
        "--record",
        metavar="FILE",
        help="write a recording (.mcap: Foxglove scene, poses and event log)",
    )
    p.add_argument(
        "--plots",
        metavar="DIR",
        help="write PNG plots to DIR: cross-track error, speed, order Gantt chart, throughput",
    )
    p.add_argument(
        "--rosbag",
        metavar="FILE.bag",
        help="write the run as a ROS 1 bag (the ROS bridge's topics and types; needs Debian's ROS)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.add_argument(
        "--view",
        action="store_true",
        help="serve a live web view of the run (pause, step, speed; submit and cancel orders); "
        "the run goes on after the scenario's orders until Ctrl-C",
    )
    p.add_argument(
        "--view-speed", type=float, default=1.0, metavar="K", help="pace of a viewed run"
    )
    p.add_argument("--view-paused", action="store_true", help="start a viewed run paused")
    from auranav.commands.view import add_server_arguments

    add_server_arguments(p, prefix="view-")
    p.set_defaults(handler=run)


def _scenario(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from dataclasses import replace

    from auranav.scenario.spec import load_scenario, with_robot_count

    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        if args.seed < 0:
            raise UsageError(f"--seed must be >= 0, got {args.seed}")
        scenario = replace(scenario, sim=replace(scenario.sim, seed=args.seed))
    if args.preset is not None:
        if is_preset_file(args.preset):
            preset = load_preset_file(Path(args.preset))
        else:
            try:
                preset = parse_preset(args.preset, where="--preset", at="")
            except InputError as error:
                raise UsageError(str(error)) from None
        scenario = replace(scenario, preset=preset.name, schema_config=preset.config)
    if args.robots is not None:
        from auranav.commands.world import world_capacity
        from auranav.world.route_graph import build_route_graph

        capacity = world_capacity(build_route_graph(scenario.world))
        if args.robots > capacity.total:
            raise UsageError(
                f"--robots {args.robots} is beyond the {scenario.world.name} world's "
                f"{capacity.describe()}"
            )
        try:
            scenario = with_robot_count(scenario, args.robots)
        except InputError as error:
            raise UsageError(f"--robots {args.robots}: {error}") from None
    return scenario


def _make_folder(folder: Path) -> None:
    """Create an output folder (and its parents) or fail with one line."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot create folder {folder}: {error.strerror}") from None


def _run_viewed(args: argparse.Namespace, fleet):  # type: ignore[no-untyped-def]
    """Run ``fleet`` behind the live view until Ctrl-C; return its summary."""
    from auranav.commands.view import build_server
    from auranav.view.fleet_feed import FeedError, InProcessFeed
    from auranav.view.live_view import LiveView

    try:
        feed = InProcessFeed(fleet, speed=args.view_speed, paused=args.view_paused)
    except FeedError as error:
        raise UsageError(str(error)) from None
    view = LiveView(feed, build_server(args, feed, prefix="view-"))
    view.start()
    print(f"live view on {view.url} (Ctrl-C ends the run)", file=sys.stderr, flush=True)
    view.wait()
    if feed.summary is None:
        raise InputError(f"the run stopped: {feed.error or 'no summary'}")
    return feed.summary


def run(args: argparse.Namespace) -> int:
    """Run the scenario and print the summary.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of ``auranav run``.

    Returns
    -------
    int
        0 when every order succeeded, 1 otherwise.
    """
    video_path = Path(args.video) if args.video else None
    if video_path is not None and video_path.suffix.lower() not in (".gif", ".mp4"):
        raise UsageError(f"--video must name a .gif or .mp4 file, got {args.video!r}")
    if args.record and Path(args.record).suffix.lower() not in RECORDING_SUFFIXES:
        raise UsageError(
            f"--record must name a {' or '.join(RECORDING_SUFFIXES)} file, got {args.record!r}"
        )
    if args.view and args.video:
        raise UsageError("--video and --view do not go together (record with --record instead)")
    if not (math.isfinite(args.video_fps) and 0 < args.video_fps <= 100):
        raise UsageError(f"--video-fps must be in (0, 100], got {args.video_fps}")
    if args.rosbag is not None and not args.rosbag.endswith(".bag"):
        raise UsageError(f"--rosbag must name a .bag file, got {args.rosbag!r}")
    scenario = _scenario(args)
    from auranav.scenario.plot_output import PlotOutput
    from auranav.scenario.recorder import Recorder, RecordingOutput, open_output
    from auranav.scenario.runner import FleetRun
    from auranav.sim.tracking_log import TrackingLog
    from auranav.viz.video import RunVideo

    log_dir = Path(args.log) if args.log else None
    staging = None
    if log_dir is not None:
        try:
            log_dir.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InputError(f"cannot create log folder {log_dir}: {error.strerror}") from None
        staging = Path(tempfile.mkdtemp(prefix=".auranav-run-", dir=log_dir))
    if video_path is not None:
        _make_folder(video_path.parent)
    tracking = TrackingLog(staging / "tracking.csv") if staging is not None else None
    video = None
    recorder: Recorder | None = None
    bag: Any = None
    outputs: list[RecordingOutput] = []
    try:
        fleet = FleetRun(scenario, tracking_log=tracking)
        if args.record:
            record_path = Path(args.record)
            _make_folder(record_path.parent)
            outputs.append(open_output(record_path))
        if args.plots:
            outputs.append(PlotOutput(args.plots))
        if args.rosbag is not None:  # a second output of the same recorder (ROS encoding in ros/)
            from auranav.ros.rosbag_output import RosbagOutput

            bag = RosbagOutput(args.rosbag)
            outputs.append(bag)
        if outputs:
            recorder = fleet.recorder(outputs)
        if video_path is not None:
            world = scenario.world
            video = RunVideo(
                video_path,
                world.image,
                world.frame,
                fps=args.video_fps,
                width_px=args.video_width,
                title=scenario.name,
            )
        if args.view:
            summary = _run_viewed(args, fleet)
        else:
            summary = fleet.run(video=video, video_period_s=VIDEO_PERIOD_S, progress=not args.json)
        if video is not None:
            video.close()
        if recorder is not None:
            recorder.close()
        if tracking is not None and staging is not None and log_dir is not None:
            tracking.close()
            events = {
                "collisions": summary.events,
                "orders": summary.to_json()["orders"],
                "parked": summary.parked,
                "wait_for": [
                    {"time_s": round(t, 2), "text": text} for t, text in fleet.traffic.wait_for.log
                ],
            }
            (staging / "events.json").write_text(json.dumps(events, indent=2) + "\n")
            for name in ("tracking.csv", "events.json"):
                (staging / name).replace(log_dir / name)
    except BaseException:
        if video is not None:
            video.discard()
        if recorder is not None:
            recorder.discard()
        else:  # the recorder was not made: drop the outputs opened so far
            for output in outputs:
                output.discard()
        if tracking is not None:
            tracking.discard()
        raise
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
    if args.json:
        json.dump(summary.to_json(), sys.stdout)
        sys.stdout.write("\n")
    else:
        print(summary.table())
        if video_path is not None:
            print(f"wrote {video_path}")
        if log_dir is not None:
            print(f"wrote {log_dir / 'tracking.csv'} and {log_dir / 'events.json'}")
        if args.record:
            print(f"wrote {args.record}")
        if args.plots:
            print(f"wrote the plots to {args.plots}")
        if bag is not None:
            print(f"wrote {args.rosbag} ({bag.messages} messages)")
    return 0 if summary.all_succeeded else 1
