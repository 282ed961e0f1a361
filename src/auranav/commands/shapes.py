"""``auranav shapes``: the path fields of the thesis's example shapes, as pictures."""

from __future__ import annotations

import argparse
from pathlib import Path

from auranav.errors import InputError
from auranav.fields.example_shapes import SHAPE_NAMES, draw_example_shape
from auranav.fields.path_fields import along_path_field, toward_path_field
from auranav.fields.path_image import line_mask
from auranav.fields.path_shape import analyse_path
from auranav.viz.field_pictures import write_field_panels, write_quiver

SHAPES_RESOLUTION_M = 0.0025
"""Resolution of the example shapes (that of the AAL maps), m/px."""


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``shapes`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "shapes",
        help="render the along/toward fields of the built-in example shapes",
        description="Render the HSV along- and toward-path fields (and quiver plots) of the "
        "thesis's example shapes (circle, rectangle, line, triangle) into a folder.",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Render the pictures.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of ``auranav shapes``.

    Returns
    -------
    int
        0 on success.
    """
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot create output folder {out}: {error.strerror}") from error
    res = SHAPES_RESOLUTION_M
    for name in SHAPE_NAMES:
        shape_img = draw_example_shape(name, size_px=240, line_width_px=8, antialias=True)
        mask = line_mask(shape_img.image)
        shape = analyse_path(mask, resolution_m=res)
        start = tuple(shape.centre_m[0]) if not shape.closed else None
        along = along_path_field(
            mask,
            resolution_m=res,
            shape=shape,
            direction="ccw" if shape.closed else None,
            start_m=start,
        )
        toward = toward_path_field(mask, resolution_m=res, shape=shape, band_m=0.05)
        write_field_panels(
            out / f"fields_{name}.png",
            [("along", along), ("toward", toward)],
            title=f"{name}: along (ccw) and toward (linear)",
        )
        write_quiver(out / f"quiver_{name}.png", along, arrows=24, title=f"{name}: along")
        print(f"wrote {out / f'fields_{name}.png'} and {out / f'quiver_{name}.png'}")
    return 0
