"""The simulated robots on an in-process bus: SimClock, executor, simulator + driver, recorders.

Controllers (schema controllers, planners, the PID line follower) are added to
:attr:`SimRig.executor` by whoever builds the stack; :meth:`SimRig.run` then runs everything
until a condition holds or the time limit passes, writing video frames on the way.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock
from auranav.bus.executor import Executor
from auranav.scenario.fleet_observer import FleetObserver
from auranav.scenario.metrics import Track
from auranav.scenario.track_recorder import TrackRecorder
from auranav.sim.config import SimConfig
from auranav.sim.driver import SimDriver
from auranav.sim.floor_map import FloorLike, TagLike
from auranav.sim.obstacles import Obstacle
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim
from auranav.sim.tracking_log import TrackingLog
from auranav.terminal_progress import progress_bar
from auranav.viz.video import RunVideo


@dataclass(frozen=True)
class RunTiming:
    """How long a run took.

    Parameters
    ----------
    sim_time_s : float
        Simulated time, seconds.
    wall_time_s : float
        Real time of the run loop, seconds.
    finished : bool
        True when the stop condition held before the time limit.
    """

    sim_time_s: float
    wall_time_s: float
    finished: bool

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per real second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")


class ProgressBar:
    """A progress bar of simulated time on stderr, drawn only on a terminal (tqdm).

    Parameters
    ----------
    total_s : float
        Simulated time at 100 %, seconds.
    label : str
        Shown before the bar.
    """

    def __init__(self, total_s: float, label: str = "run") -> None:
        self.total_s = total_s
        self.label = label
        self._bar = progress_bar(total_s, label=label, unit="s sim")

    def update(self, sim_s: float, note: str = "") -> None:
        """Move the bar to the current simulated time.

        Parameters
        ----------
        sim_s : float
            Simulated time so far, seconds.
        note : str
            Extra text after the bar.
        """
        self._bar.n = min(sim_s, self.total_s)
        if note:
            self._bar.set_postfix_str(note, refresh=False)
        self._bar.refresh()

    def close(self) -> None:
        """Remove the bar."""
        self._bar.close()


class SimRig:
    """Simulated AMiRos on an in-process bus with a simulated clock.

    Parameters
    ----------
    floor : FloorLike
        The world (its gray image and frame).
    robots : sequence of RobotSpec
        Names and start poses.
    tags : sequence of TagLike
        RFID tags.
    obstacles : sequence of Obstacle
        Static obstacles.
    config : SimConfig
        Simulator settings (rates, noise, collision policy).
    seed : int
        Seeds the simulator's noise.
    tracking_log : TrackingLog or None
        Also write the tracking log to this file (the caller closes it).
    track_spill_dir : Path or None
        Stream the in-memory tracking log to this folder (long runs: memory stays flat).
    """

    def __init__(
        self,
        floor: FloorLike,
        robots: Sequence[RobotSpec],
        *,
        tags: Sequence[TagLike] = (),
        obstacles: Sequence[Obstacle] = (),
        config: SimConfig | None = None,
        seed: int = 0,
        tracking_log: TrackingLog | None = None,
        track_spill_dir: Path | None = None,
    ) -> None:
        self.clock = SimClock()
        self.bus = Bus(clock=self.clock, node="fleet")
        self.executor = Executor(self.bus)
        self.recorder = TrackRecorder(tracking_log, track_spill_dir)
        self.sim = AmiroSim(
            floor,
            robots,
            tags=tags,
            obstacles=obstacles,
            config=config,
            tracking_log=self.recorder,  # type: ignore[arg-type]
        )
        self.driver = SimDriver(self.sim, self.bus, seed=seed)
        self.driver_job = self.executor.add(self.driver, rate_hz=self.driver.rate_hz, name="sim")
        self.observer = FleetObserver(self.bus, self.sim.robot_names, sensors=False)
        self.robot_names = self.sim.robot_names

    def tracks(self) -> list[Track]:
        """Return the noise-free tracking log of every robot, in bus time."""
        return self.recorder.tracks()

    def run(
        self,
        done: Callable[[], bool],
        *,
        time_limit_s: float,
        video: RunVideo | None = None,
        video_period_s: float = 0.2,
        states: Callable[[], Mapping[str, str]] | None = None,
        progress: ProgressBar | None = None,
        check_period_s: float = 0.1,
    ) -> RunTiming:
        """Run until ``done()`` (checked every ``check_period_s``) or ``time_limit_s``.

        Parameters
        ----------
        done : callable
            Stop condition.
        time_limit_s : float
            Longest run, seconds of simulated time.
        video : RunVideo or None
            Receives a frame every ``video_period_s`` of simulated time.
        video_period_s : float
            Simulated seconds between video frames.
        states : callable or None
            Returns robot name -> plan state name (for the video labels).
        progress : ProgressBar or None
            Updated as the run goes.
        check_period_s : float
            Simulated seconds between checks of ``done``.

        Returns
        -------
        RunTiming
        """
        flag = {"done": False}

        def check() -> None:
            if done():
                flag["done"] = True
            if progress is not None:
                progress.update(self.clock.now_s())

        check_job = self.executor.add(check, rate_hz=1.0 / check_period_s, name="check")
        video_job = None
        if video is not None:

            def frame() -> None:
                if not self.driver.started:
                    return
                names = states() if states is not None else {}
                video.add_frame(self.clock.now_s(), self.observer.frames(self.sim.true_pose, names))

            video_job = self.executor.add(frame, rate_hz=1.0 / video_period_s, name="video")
        start = time.perf_counter()
        try:
            self.executor.run_until_done(lambda: flag["done"], timeout_s=time_limit_s)
        finally:
            wall = time.perf_counter() - start
            self.executor.remove(check_job)
            if video_job is not None:
                self.executor.remove(video_job)
            if progress is not None:
                progress.close()
        return RunTiming(self.clock.now_s(), wall, flag["done"])
