"""``auranav fields``: turn a path image into its along- and toward-path vector fields (npz)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from auranav.errors import UsageError
from auranav.fields.path_fields import along_path_field, toward_path_field
from auranav.fields.path_image import line_mask, read_path_image
from auranav.fields.path_shape import analyse_path
from auranav.files import atomic_write
from auranav.terminal_progress import Stages
from auranav.viz.field_pictures import write_field_panels


def _point(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X,Y in metres (for example 0.5,1.2), got {text!r}"
        ) from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise argparse.ArgumentTypeError(f"expected finite X,Y in metres, got {text!r}")
    return (x, y)


def _metres(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of metres, got {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``fields`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "fields",
        help="path image -> along-path and toward-path vector fields (npz)",
        description=(
            "Compute the along-path field (contour and redye) and the toward-path field "
            "(redye center) of a path image: one dark line (closed or open, no crossing) on "
            "a light background. World frame: x right, y up, origin at the lower-left corner."
        ),
    )
    p.add_argument("image", help="path image (PNG, JPEG, ...; gray, RGB or RGBA)")
    p.add_argument(
        "--resolution",
        type=_metres,
        required=True,
        metavar="M_PER_PX",
        help="image resolution in metres per pixel",
    )
    p.add_argument(
        "--direction",
        choices=("ccw", "cw"),
        help="travel sense of a closed path (world frame, y up)",
    )
    p.add_argument(
        "--start",
        type=_point,
        metavar="X,Y",
        help="for an open path: world point in metres; the end nearest to it is the start",
    )
    p.add_argument(
        "--band",
        type=_metres,
        default=0.05,
        metavar="M",
        help="half-width of the tolerance band around the centre line, m (default 0.05)",
    )
    p.add_argument(
        "--toward-profile",
        choices=("constant", "linear"),
        default="linear",
        help="toward-field length: constant (thesis) or linear up to the band edge",
    )
    p.add_argument("--out", required=True, metavar="FILE.npz", help="output file (.npz)")
    p.add_argument(
        "--preview",
        metavar="FILE.png",
        help="also write the HSV picture of both fields side by side",
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Compute both fields and write them.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of ``auranav fields``.

    Returns
    -------
    int
        0 on success (errors raise).
    """
    if args.resolution <= 0:
        raise UsageError(f"--resolution must be a positive number of m/px, got {args.resolution}")
    if args.band <= 0:
        raise UsageError(f"--band must be a positive number of metres, got {args.band}")
    out = Path(args.out)
    if out.suffix != ".npz":
        raise UsageError(f"--out must name a .npz file, got {out}")
    if args.preview is not None and Path(args.preview).suffix.lower() != ".png":
        raise UsageError(f"--preview must name a .png file, got {args.preview}")
    steps = ["read", "shape", "along", "toward", "write"] + (["preview"] if args.preview else [])
    with Stages(steps, label="fields") as progress:
        progress.step("read")
        mask = line_mask(read_path_image(args.image))
        progress.step("shape")
        shape = analyse_path(mask, resolution_m=args.resolution)
        progress.step("along")
        along = along_path_field(
            mask,
            resolution_m=args.resolution,
            direction=args.direction,
            start_m=args.start,
            shape=shape,
        )
        progress.step("toward")
        toward = toward_path_field(
            mask,
            resolution_m=args.resolution,
            band_m=args.band,
            profile=args.toward_profile,
            shape=shape,
        )

        def write(tmp: Path) -> None:
            with tmp.open("wb") as fh:
                np.savez_compressed(
                    fh,
                    along=along.vectors,
                    toward=toward.vectors,
                    along_mask=along.mask,
                    toward_mask=toward.mask,
                    resolution=np.float64(args.resolution),
                    origin=np.asarray(along.frame.origin_m, dtype=np.float64),
                )

        progress.step("write")
        atomic_write(out, write)
        if args.preview is not None:
            progress.step("preview")
            write_field_panels(
                args.preview, [("along", along), ("toward", toward)], title=Path(args.image).name
            )
    kind = "closed" if shape.closed else "open"
    print(
        f"{args.image}: {kind} path, {shape.length_m:.3f} m; wrote {out}"
        + (f" and {args.preview}" if args.preview else "")
    )
    return 0
