"""``auranav world``: check a world (summary and graph picture) and print routes."""

from __future__ import annotations

import argparse
import math
import re

from auranav.errors import InputError, PlacedInputError
from auranav.planning.traffic_map import Capacity
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import RouteGraph, build_route_graph
from auranav.world.routes import Route, route
from auranav.world.track_parameters import derive_track_parameters
from auranav.world.world import BUILTIN_WORLDS, load_world


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``world`` subcommand (``check`` and ``route``).

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "world",
        help="check a world file (route graph summary, picture) and print routes",
        description=(
            "World files: a YAML file (map image or vector layout, direction, tags) or a "
            f"built-in name ({', '.join(BUILTIN_WORLDS)}). Stations are named as in the world "
            "file (any case; spaces, '_' and '-' alike) or given by tag id."
        ),
    )
    sub = p.add_subparsers(dest="world_command", metavar="ACTION", parser_class=type(p))
    sub.required = True
    check = sub.add_parser(
        "check",
        help="extract the route graph; print stations, forks, loop length and edges",
        description="Extract the route graph of a world and print its summary.",
    )
    check.add_argument("world", help="world YAML file or built-in name")
    check.add_argument(
        "--png",
        metavar="FILE",
        help="also draw the graph over the map to FILE (a failed check: the map with the "
        "problem marked where it is)",
    )
    check.set_defaults(handler=_check)
    init = sub.add_parser(
        "init",
        help="propose a world file for a drawn map: stations and switch tags, labelled PNG",
        description=(
            "Read a map image, find the track (transit loop, forks, side tracks, crossbars) and "
            "write a world file to edit: a station at every crossbar and dead end (Station 1, "
            "2, ...), a switch tag at every fork where a route leaves or joins the loop, and a "
            "PNG of the proposal with every tag labelled (OUT with .labels.png for .yaml)."
        ),
    )
    init.add_argument("image", help="map image (PNG; black lines on white)")
    init.add_argument(
        "--resolution", type=float, required=True, metavar="M", help="metres per pixel"
    )
    init.add_argument(
        "--direction", choices=("ccw", "cw"), default="ccw", help="travel sense of the loop"
    )
    init.add_argument("--out", default="world.yaml", metavar="FILE", help="world file to write")
    init.add_argument(
        "--force", action="store_true", help="overwrite OUT if it exists (never the image)"
    )
    init.set_defaults(handler=_init)
    rt = sub.add_parser(
        "route",
        help="print the legs of the route between two stations",
        description=(
            "Print the legs of the shortest legal route. FROM is a station or a pose on the "
            "line given as X,Y or X,Y,HEADING_DEG (metres, degrees); FROM = TO is one full lap."
        ),
    )
    rt.add_argument("world", help="world YAML file or built-in name")
    rt.add_argument("start", metavar="FROM", help="start station (name or tag id) or X,Y[,DEG]")
    rt.add_argument("goal", metavar="TO", help="goal station (name or tag id)")
    rt.set_defaults(handler=_route)


def _summary(graph: RouteGraph) -> list[str]:
    world = graph.world
    g = graph.graph
    frame = world.frame
    source = str(world.source) if world.source else "built-in"
    loop = set(graph.loop)
    forks = graph.forks
    ends = [n for n, d in g.nodes(data=True) if d["kind"] == "end"]
    unusable = [e for e in g.edges if not g.edges[e]["usable"]]
    two_way = {frozenset(e) for e in g.edges if g.edges[e]["two_way"]}
    lines = [
        f"world {world.name} ({source}): {frame.width}x{frame.height} px at "
        f"{frame.resolution_m:g} m/px, origin ({frame.origin_m[0]:g}, {frame.origin_m[1]:g}) m, "
        f"hash {world.content_hash[:12]}",
        f"transit loop: {graph.loop_length_m:.3f} m, {world.direction}, "
        f"{sum(1 for n in forks if n in loop)} forks on it",
        f"network: {len(graph.network.nodes)} nodes ({len(forks)} forks, {len(ends)} dead ends), "
        f"{len(graph.network.edges)} edges; line width {graph.network.line_width_m * 1000:.1f} mm; "
        f"{len(graph.network.markers_m)} crossbars",
        f"route graph: {g.number_of_nodes()} nodes, {g.number_of_edges()} edges "
        f"({len(unusable)} unusable, {len(two_way)} two-way)",
    ]
    order = [str(t) for n in graph.loop for t in g.nodes[n]["tags"]]
    lines.append(f"tags along the loop ({world.direction}): {' '.join(order) or 'none'}")
    lines.append(f"stations ({len(world.stations)}):")
    for tag in world.stations:
        lap = route(graph, tag, tag)
        leave = next((leg for leg in lap.legs if leg.kind is LegKind.LEAVE), None)
        descend = next((leg for leg in lap.legs if leg.kind is LegKind.DESCEND), None)
        node = graph.tag_nodes[tag.id]
        where = (
            "dead-end spur"
            if g.nodes[node]["kind"] == "end"
            else "transit loop"
            if node in loop
            else "side track"
        )
        via = []
        if descend is not None and descend.start_tag is not None:
            via.append(f"reached from {descend.start_tag.id}")
        if leave is not None:
            via.append(f"left via {leave.end_tag.id}")
        lines.append(
            f"  {tag.label}: {where}, {', '.join(via) or 'on the loop'}; lap {lap.length_m:.3f} m"
        )
    lines.append("parameters from the geometry (AAL values are upper limits):")
    lines.extend(f"  {reason}" for reason in derive_track_parameters(graph).reasons)
    lines.append("edges:")
    for u, v, d in sorted(g.edges(data=True), key=lambda e: (e[0], e[1])):
        role = (
            "unusable"
            if not d["usable"]
            else "loop"
            if d["loop"]
            else "two-way"
            if d["two_way"]
            else "one-way"
        )
        tags_u = ",".join(map(str, g.nodes[u]["tags"]))
        tags_v = ",".join(map(str, g.nodes[v]["tags"]))
        lines.append(
            f"  {u}{'[' + tags_u + ']' if tags_u else ''} -> "
            f"{v}{'[' + tags_v + ']' if tags_v else ''}: {d['length_m']:.3f} m {role}"
        )
    return lines


def world_capacity(graph: RouteGraph) -> Capacity:
    """Return the robots a world holds at the traffic manager's headway.

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.

    Returns
    -------
    Capacity
    """
    from auranav.planning.config import TrafficConfig
    from auranav.planning.traffic_map import traffic_map_from_graph

    return traffic_map_from_graph(graph).capacity(TrafficConfig())


def _check(args: argparse.Namespace) -> int:
    from auranav.terminal_progress import Stages

    with Stages(["load", "route graph"] + (["picture"] if args.png else []), label="check") as bar:
        bar.step("load")
        world = load_world(args.world)
        bar.step("route graph")
        try:
            graph = build_route_graph(world)
        except PlacedInputError as problem:
            if args.png:  # the map with the problem marked where it is, then the error
                from auranav.world.drawing import draw_world_problems

                bar.step("picture")
                path = draw_world_problems(world, [problem], args.png)
                x, y = problem.position_m
                print(f"wrote {path} ({problem.label} marked at ({x:.3f}, {y:.3f}) m)")
            raise
        if args.png:
            from auranav.world.drawing import draw_route_graph

            bar.step("picture")
            path = draw_route_graph(graph, args.png)
    for line in _summary(graph):
        print(line)
    print(world_capacity(graph).describe())
    if args.png:
        print(f"wrote {path}")
    return 0


def _init(args: argparse.Namespace) -> int:
    from pathlib import Path

    import yaml

    from auranav.fields.grid_frame import GridFrame
    from auranav.files import atomic_write
    from auranav.world.drawing import draw_route_graph
    from auranav.world.proposal import proposal_spec, propose_world
    from auranav.world.world import make_world, read_map_image

    image_path = Path(args.image)
    out = Path(args.out)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"--out must name a .yaml file, got {out}")
    if out.exists() and not args.force:
        raise InputError(f"{out} exists; pass --force to overwrite it")
    if not (math.isfinite(args.resolution) and args.resolution > 0):
        raise InputError(
            f"--resolution must be a positive number of metres per pixel, got {args.resolution}"
        )
    image = read_map_image(image_path)
    frame = GridFrame(image.shape[0], image.shape[1], float(args.resolution))
    world = make_world(out.stem, image, frame, args.direction, [], source=out)
    proposal = propose_world(world)
    try:
        relative = str(image_path.resolve().relative_to(out.resolve().parent))
    except ValueError:
        relative = str(image_path.resolve())
    spec = proposal_spec(proposal, relative)
    text = yaml.safe_dump(spec, sort_keys=False)

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    atomic_write(out, write)
    picture = draw_route_graph(proposal.graph, out.with_name(out.stem + ".labels.png"))
    stations = proposal.world.stations
    forks = [t for t in proposal.world.tags if t.station is None]
    print(f"wrote {out}: {len(stations)} stations, {len(forks)} switch tags")
    for t in proposal.world.tags:
        print(f"  {t.label}: ({t.x_m:.3f}, {t.y_m:.3f}) m")
    print(f"wrote {picture} (the proposal over the map, every tag labelled)")
    return 0


def _parse_start(text: str) -> str | tuple[float, ...]:
    if not re.fullmatch(r"\s*-?[0-9.eE+-]+\s*(,\s*-?[0-9.eE+-]+\s*){1,2}", text):
        return text
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        return text
    if len(values) == 3:
        values[2] = math.radians(values[2])
    return tuple(values)


def format_route(r: Route) -> list[str]:
    """Return the lines ``auranav world route`` prints for a route.

    Parameters
    ----------
    r : Route
        The route.

    Returns
    -------
    list of str
    """
    start = r.start.label if r.start else f"pose {r.start_pose}"
    lines = [f"route {start} -> {r.goal.label}: {r.length_m:.3f} m in {len(r.legs)} legs"]
    for i, leg in enumerate(r.legs, 1):
        begin = str(leg.start_tag.id) if leg.start_tag else "pose"
        passed = " ".join(str(t.id) for t in leg.tags_passed)
        lines.append(
            f"  {i}. {leg.kind.value:<7} {begin:>5} -> {leg.end_tag.id:<5} {leg.length_m:6.3f} m"
            f"  band +-{leg.band_m:.2f} m  overlap {leg.overlap_before_m:.2f}/"
            f"{leg.overlap_after_m:.2f} m" + (f"  passing {passed}" if passed else "")
        )
        lines.append(f"     key {leg.key.digest}")
    return lines


def _route(args: argparse.Namespace) -> int:
    world = load_world(args.world)
    graph = build_route_graph(world)
    start = _parse_start(args.start)
    if isinstance(start, tuple) and len(start) not in (2, 3):
        raise InputError(f"a start pose is X,Y or X,Y,HEADING_DEG, got {args.start!r}")
    params = derive_track_parameters(graph).route_params()
    for line in format_route(route(graph, start, args.goal, params)):
        print(line)
    return 0
