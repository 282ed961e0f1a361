"""The recorder, its MCAP output and its plots (issue 14).

One two-robot run on the Assembly Line is recorded at 10 Hz into two outputs of one recorder:
an MCAP file, read back with ``mcap`` (and ``mcap-protobuf-support`` to decode the Foxglove
messages): channels, schemas, counts, time order, the recorded poses against the simulator's
noise-free tracking log; and the plots (PNG files, the cross-track series against the run's
summary, the Gantt chart's colours).
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from PIL import Image

from auranav.bus.messages import Message, Odometry
from auranav.cli import main
from auranav.errors import InputError
from auranav.scenario.fleet_frame import FleetFrame
from auranav.scenario.mcap_output import McapOutput
from auranav.scenario.plot_output import PlotOutput
from auranav.scenario.recorder import (
    LogEntry,
    LogLevel,
    Recorder,
    RecordingOutput,
    RecordingScene,
    open_output,
)
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import parse_scenario
from auranav.scenario.summary import RunSummary
from auranav.viz.run_plots import PLOT_FILES, STATE_COLOURS

LOOP_Y_M = 1.9647

SCENARIO = {
    "world": "aal",
    "seed": 4,
    "time_limit_s": 120,
    "robots": [
        {"name": "amiro1", "x_m": 2.30, "y_m": LOOP_Y_M, "heading_deg": 0},
        {"name": "amiro2", "x_m": 1.60, "y_m": LOOP_Y_M, "heading_deg": 0},
    ],
    "orders": [{"robot": "amiro1", "to": "Testing"}, {"robot": "amiro2", "to": "Stock 2"}],
}


@pytest.fixture(scope="module")
def recorded(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[FleetRun, RunSummary, Recorder, Path]:
    folder = tmp_path_factory.mktemp("rec")
    path = folder / "run.mcap"
    fleet = FleetRun(parse_scenario(SCENARIO, name="recorded"))
    recorder = fleet.recorder([open_output(path), PlotOutput(folder / "plots")])
    summary = fleet.run()
    recorder.close()
    return fleet, summary, recorder, path


def read(path: Path) -> list[tuple[str, str, int, object]]:
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [
            (channel.topic, schema.name, message.log_time, proto)
            for schema, channel, message, proto in reader.iter_decoded_messages(
                log_time_order=False
            )
        ]


def test_issue_14_mcap_has_foxglove_channels_and_counts(recorded) -> None:
    fleet, summary, recorder, path = recorded
    assert all(o.status == "succeeded" for o in summary.orders), summary.orders
    with path.open("rb") as stream:
        summary_section = make_reader(stream).get_summary()
    assert summary_section is not None
    channels = {
        c.topic: (summary_section.schemas[c.schema_id].name, c.message_encoding)
        for c in summary_section.channels.values()
    }
    assert channels == {
        "/map": ("foxglove.SceneUpdate", "protobuf"),
        "/robots": ("foxglove.SceneUpdate", "protobuf"),
        "/vectors": ("foxglove.SceneUpdate", "protobuf"),
        "/legs": ("foxglove.SceneUpdate", "protobuf"),
        "/events": ("foxglove.Log", "protobuf"),
        "/amiro1/pose": ("foxglove.PoseInFrame", "protobuf"),
        "/amiro2/pose": ("foxglove.PoseInFrame", "protobuf"),
    }
    counts = Counter(topic for topic, *_ in read(path))
    frames = recorder.frames
    # 10 Hz over the whole run (plus the last frame at the end)
    assert abs(frames - 10 * summary.sim_time_s) <= 3
    assert counts["/map"] == 1
    assert counts["/robots"] == counts["/vectors"] == frames
    assert counts["/amiro1/pose"] == counts["/amiro2/pose"] == frames
    # a leg per change: at least one leg each for both robots, at most one update per frame
    assert 2 <= counts["/legs"] <= frames


def test_issue_14_mcap_is_in_time_order_and_poses_match_the_tracking_log(recorded) -> None:
    fleet, summary, recorder, path = recorded
    messages = read(path)
    times = [t for _, _, t, _ in messages]
    assert times == sorted(times)
    assert times[0] >= 0 and times[-1] <= summary.sim_time_s * 1e9 + 1
    track = {t.robot: t for t in fleet.rig.tracks()}["amiro1"]
    checked = 0
    for topic, _, log_time, proto in messages:
        if topic != "/amiro1/pose":
            continue
        t_s = log_time / 1e9
        stamp = proto.timestamp.seconds + proto.timestamp.nanos / 1e9  # type: ignore[attr-defined]
        assert stamp == pytest.approx(t_s, abs=1e-9)
        assert proto.frame_id == "map"  # type: ignore[attr-defined]
        i = int(np.argmin(np.abs(track.time_s - t_s)))
        if abs(track.time_s[i] - t_s) > 1e-6:
            continue  # the tracking log runs at 15 Hz, the recording at 10 Hz
        position = proto.pose.position  # type: ignore[attr-defined]
        assert position.x == pytest.approx(track.pose[i, 0], abs=0.01)
        assert position.y == pytest.approx(track.pose[i, 1], abs=0.01)
        checked += 1
    assert checked > 20


def test_issue_14_mcap_scene_and_event_log(recorded) -> None:
    fleet, summary, recorder, path = recorded
    messages = read(path)
    (map_update,) = [p for topic, _, _, p in messages if topic == "/map"]
    (entity,) = map_update.entities  # type: ignore[attr-defined]
    assert entity.id == "map" and entity.frame_id == "map"
    assert len(entity.lines) == len(fleet.graph.network.edges)
    assert {t.text for t in entity.texts} >= {"Stock 1", "Testing", "Assembly 2"}
    robots = [p for topic, _, _, p in messages if topic == "/robots"]
    assert {e.id for e in robots[-1].entities} == {"amiro1", "amiro2"}  # type: ignore[attr-defined]
    labels = {t.text for u in robots for e in u.entities for t in e.texts}  # type: ignore[attr-defined]
    assert any("navigate_to_descent" in label for label in labels)
    vectors = [p for topic, _, _, p in messages if topic == "/vectors"]
    arrows = max(len(e.arrows) for u in vectors for e in u.entities)  # type: ignore[attr-defined]
    assert arrows >= 3  # at least two schemas and their sum at some moment
    events = [p.message for topic, _, _, p in messages if topic == "/events"]  # type: ignore[attr-defined]
    assert "order 1 amiro1 -> Testing: succeeded" in events
    assert "order 2 amiro2 -> Stock 2: succeeded" in events
    assert any(e.startswith("navigate_to_goal, leg") for e in events)


def test_issue_14_a_discarded_recording_leaves_no_file(tmp_path: Path) -> None:
    target = tmp_path / "kept.mcap"
    target.write_bytes(b"old")
    fleet = FleetRun(parse_scenario({**SCENARIO, "time_limit_s": 1}, name="short"))
    recorder = fleet.recorder([McapOutput(target)])
    fleet.rig.executor.run_until(0.5)
    assert recorder.frames > 0
    recorder.discard()
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.mcap"]


def test_issue_14_recording_formats_are_checked(tmp_path: Path, capsys) -> None:
    with pytest.raises(InputError, match=r"format must be one of \.mcap, got '\.bagz'"):
        open_output(tmp_path / "x.bagz")
    with pytest.raises(InputError, match="does not exist"):
        open_output(tmp_path / "missing" / "x.mcap")
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "thesis_lap", "--record", str(tmp_path / "x.txt")])
    assert exit_info.value.code == 2
    assert "--record must name a .mcap file, got" in capsys.readouterr().err


def test_issue_14_plots_of_the_run(recorded) -> None:
    fleet, summary, recorder, path = recorded
    (plots,) = [o for o in recorder.outputs if isinstance(o, PlotOutput)]
    assert sorted(p.name for p in plots.files) == sorted(PLOT_FILES)
    for file in plots.files:
        with Image.open(file) as image:
            assert image.format == "PNG" and image.width >= 800
    series = {s.name: s for s in plots.series()}
    for order in summary.orders:
        robot = series[order.robot]
        during = (robot.time_s >= order.start_s) & (robot.time_s <= order.end_s)
        xte_mm = 1000 * robot.xte_m[during]
        xte_mm = xte_mm[np.isfinite(xte_mm)]
        # the 10 Hz true poses against the same centre lines as the summary's 15 Hz log
        assert xte_mm.size > 5 * (order.end_s - order.start_s)
        assert np.median(xte_mm) < 3 * max(order.mean_xte_mm, 0.5)
        assert xte_mm.max() <= order.max_xte_mm + 2.0
    speed = series["amiro1"].speed_mps
    assert 0.05 < np.nanmax(speed) < 0.2
    assert "navigate_to_descent" in series["amiro1"].states
    # the Gantt chart shows the transit state's colour
    with Image.open(path.parent / "plots" / "orders.png") as image:
        colours = {tuple(c) for c in np.asarray(image.convert("RGB")).reshape(-1, 3)[::7]}
    hex_colour = STATE_COLOURS["navigate_to_descent"].lstrip("#")
    assert tuple(int(hex_colour[i : i + 2], 16) for i in (0, 2, 4)) in colours


class CallLog(RecordingOutput):
    """An output that notes every call (the protocol's order), asking for amiro1's odometry."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, float]] = []

    def bus_topics(self, robots):  # type: ignore[no-untyped-def]
        return [("/amiro1/odom", Odometry)]

    def open(self, scene: RecordingScene) -> None:
        self.calls.append(("open", math.nan))

    def write_frame(self, frame: FleetFrame) -> None:
        self.calls.append(("frame", frame.time_s))

    def write_log(self, entry: LogEntry) -> None:
        self.calls.append(("log", entry.time_s))

    def write_message(self, time_s: float, topic: str, message: Message) -> None:
        self.calls.append(("message", time_s))

    def close(self) -> None:
        self.calls.append(("close", math.nan))

    def discard(self) -> None:
        self.calls.append(("discard", math.nan))


def test_issue_14_raw_messages_before_the_first_frame_are_kept(tmp_path: Path) -> None:
    # a ROS bag wants every odometry message, also those before the first pose is known
    fleet = FleetRun(parse_scenario({**SCENARIO, "time_limit_s": 1}, name="short"))
    output = CallLog()
    odoms: list[Odometry] = []
    fleet.rig.bus.subscribe("/amiro1/odom", Odometry, odoms.append)
    first_pose_s = 0.35

    def poses():  # type: ignore[no-untyped-def]
        return fleet.true_poses() if fleet.rig.clock.now_s() >= first_pose_s else None

    recorder = Recorder(fleet.rig.bus, fleet.scene(), [output], poses=poses)
    recorder.add_to(fleet.rig.executor)
    recorder.log(LogLevel.INFO, "test", "before the first frame")
    fleet.rig.executor.run_until(0.8)
    recorder.close()
    kinds = [kind for kind, _ in output.calls]
    assert kinds[0] == "open" and kinds[-1] == "close"
    first_frame = kinds.index("frame")
    frame_s = output.calls[first_frame][1]
    assert frame_s >= first_pose_s
    early = [t for kind, t in output.calls[1:first_frame] if kind == "message"]
    assert early and early[0] < first_pose_s and early[-1] <= frame_s  # kept, then the frame
    assert "log" in kinds[1:first_frame]
    times = [t for kind, t in output.calls if kind in ("message", "log", "frame")]
    assert times == sorted(times)  # non-decreasing bus time, backlog included
    assert kinds.count("message") == len(odoms)  # none lost
