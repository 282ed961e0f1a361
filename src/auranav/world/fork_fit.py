"""Y-fork fitting (line-network step 4).

The skeleton of two strokes merging at a shallow angle forks where the white gap between them
opens, several line widths past the true tangent point. :func:`fix_forks` fits the three
branches near each Y fork as circles (or lines) through one common tangent point, moves the
junction there, and re-joins the arms with tangent curves. Pixel coordinates, on a
:class:`PixelGraph`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auranav.fields import polyline
from auranav.world.line_trace import PixelGraph


def _circle_distance(
    q: NDArray[np.float64], normal: NDArray[np.float64], kappa: float
) -> NDArray[np.float64]:
    """Signed distance of points q (relative to T) from the circle of curvature kappa through T.

    The circle is tangent at T to the line with unit normal ``normal``; kappa may be 0 (the
    line itself). Rationalised form, exact and stable for kappa -> 0.
    """
    nq = q @ normal
    qq = np.einsum("ij,ij->i", q, q)
    root = np.sqrt(np.maximum(1.0 - 2.0 * kappa * nq + kappa**2 * qq, 0.0))
    return (kappa * qq - 2.0 * nq) / (1.0 + root)  # type: ignore[no-any-return]


def _circle_distance_jacobian(
    q: NDArray[np.float64], theta: float, kappa: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return the derivatives of :func:`_circle_distance` by T (N, 2), tangent angle, kappa.

    The normal is ``(-sin theta, cos theta)``; q is relative to T.
    """
    normal = np.array([-math.sin(theta), math.cos(theta)])
    dnormal = np.array([-math.cos(theta), -math.sin(theta)])
    nq = q @ normal
    mq = q @ dnormal
    qq = np.einsum("ij,ij->i", q, q)
    root = np.sqrt(np.maximum(1.0 - 2.0 * kappa * nq + kappa**2 * qq, 0.0))
    safe = np.maximum(root, 1e-12)
    a = kappa * qq - 2.0 * nq
    b = 1.0 + root
    da_dt = -2.0 * kappa * q + 2.0 * normal
    db_dt = (kappa * normal - kappa**2 * q) / safe[:, None]
    d_t = (da_dt * b[:, None] - a[:, None] * db_dt) / (b**2)[:, None]
    d_theta = (-2.0 * mq * b - a * (-kappa * mq / safe)) / b**2
    d_kappa = (qq * b - a * ((-nq + kappa * qq) / safe)) / b**2
    return d_t, d_theta, d_kappa


def fit_fork(
    stem: NDArray[np.float64],
    arms: tuple[NDArray[np.float64], NDArray[np.float64]],
    width_px: float,
) -> NDArray[np.float64] | None:
    """Return the tangent point of a Y fork, or None when the fit is not trustworthy.

    All three branches leave the true junction T along one tangent line; each is modelled near T
    as a circle (or line) of its own curvature through T. The arms are fitted on their clean
    parts (past where the strokes separate), the stem on its part beyond T; T, the tangent angle
    and the three curvatures are fitted together (Gauss-Newton), re-choosing the stem window
    from the current T a few times.
    """
    from scipy.optimize import least_squares

    w = width_px
    arm_pts = []
    for arm in arms:
        length = polyline.length(arm)
        s1 = min(7 * w, length - 1.5 * w)
        if s1 - w < 1.5 * w:
            return None
        arm_pts.append(polyline.cut(arm, w, s1))
    stem_len = polyline.length(stem)
    stem_arc = polyline.arclength(stem)
    stem_dir = polyline.direction(stem, 3 * w)
    t = stem[0] + 3 * w * stem_dir  # first guess: a little behind the skeleton junction
    theta = math.atan2(-stem_dir[1], -stem_dir[0])
    params = np.array([t[0], t[1], theta, 0.0, 0.0, 0.0])
    for _ in range(3):
        s_t = float(stem_arc[polyline.nearest_vertex(stem, params[:2])])
        lo, hi = s_t + 0.5 * w, min(s_t + 6 * w, stem_len - 2 * w)
        if hi - lo < 1.5 * w:
            return None
        stem_pts = polyline.cut(stem, lo, hi)

        def residuals(
            x: NDArray[np.float64], stem_pts: NDArray[np.float64] = stem_pts
        ) -> NDArray[np.float64]:
            tp = x[:2]
            normal = np.array([-math.sin(x[2]), math.cos(x[2])])
            return np.concatenate(
                [
                    _circle_distance(stem_pts - tp, normal, x[3]),
                    _circle_distance(arm_pts[0] - tp, normal, x[4]),
                    _circle_distance(arm_pts[1] - tp, normal, x[5]),
                ]
            )

        def jacobian(
            x: NDArray[np.float64], stem_pts: NDArray[np.float64] = stem_pts
        ) -> NDArray[np.float64]:
            blocks = (stem_pts, arm_pts[0], arm_pts[1])
            rows = []
            for k, pts in enumerate(blocks):
                d_t, d_theta, d_kappa = _circle_distance_jacobian(pts - x[:2], x[2], x[3 + k])
                block = np.zeros((len(pts), 6))
                block[:, :2] = d_t
                block[:, 2] = d_theta
                block[:, 3 + k] = d_kappa
                rows.append(block)
            return np.vstack(rows)

        fit = least_squares(
            residuals,
            params,
            jac=jacobian,
            method="lm",
            x_scale=[w, w, 0.1, 0.01, 0.01, 0.01],
        )
        if not fit.success or not np.all(np.isfinite(fit.x)):
            return None
        params = fit.x
    rms = float(np.sqrt(np.mean(fit.fun**2)))
    if rms > 0.5 * w:
        return None
    return params[:2].copy()


def fix_forks(graph: PixelGraph, width_px: float) -> None:
    """Move each Y fork's node back along its stem to the branches' common tangent point."""
    reach = 3 * width_px
    for n in list(graph.pos):
        inc = graph.incident(n)
        if len(inc) != 3 or len({e for e, _ in inc}) != 3:
            continue
        branches = [graph.branch(e, s) for e, s in inc]
        dirs = [polyline.direction(b, reach) for b in branches]
        pairs = [(0, 1, 2), (0, 2, 1), (1, 2, 0)]
        i, j, k = min(pairs, key=lambda p: polyline.angle_deg(dirs[p[0]], dirs[p[1]]))
        if (
            polyline.angle_deg(dirs[i], dirs[j]) >= 90
            or min(polyline.angle_deg(dirs[k], dirs[i]), polyline.angle_deg(dirs[k], dirs[j]))
            <= 120
        ):
            continue  # not a Y fork (the route graph reports it)
        stem = branches[k]
        t = fit_fork(stem, (branches[i], branches[j]), width_px)
        if t is None:
            continue
        # T must lie on the stem, behind the skeleton junction
        arc = polyline.arclength(stem)
        dist = np.linalg.norm(stem - t, axis=1)
        m = int(np.argmin(dist))
        s_t = float(arc[m])
        if dist[m] > width_px or not (
            0.0 < s_t < min(8 * width_px, polyline.length(stem) - 1.5 * width_px)
        ):
            continue
        t_on = polyline.point_at(stem, s_t)
        graph.pos[n] = t_on.copy()
        e_s, s_s = inc[k]
        graph.set_branch(e_s, s_s, np.vstack([t_on, stem[m + 1 :]]))
        for (e_arm, s_arm), arm in zip((inc[i], inc[j]), (branches[i], branches[j]), strict=True):
            # re-join: a tangent blend from T to the arm's clean part, one line width past
            # where the strokes part
            s0 = 1.0 * width_px
            p0 = polyline.point_at(arm, s0)
            rest = arm[polyline.arclength(arm) > s0]
            lead = _blend(
                t_on, -polyline.direction(stem, reach), p0, polyline.direction(rest, reach)
            )
            graph.set_branch(e_arm, s_arm, np.vstack([lead, p0, rest]))


def _blend(
    p0: NDArray[np.float64],
    d0: NDArray[np.float64],
    p1: NDArray[np.float64],
    d1: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Points of a cubic Hermite curve from p0 (heading d0) to p1 (heading d1), p1 excluded."""
    chord = float(np.linalg.norm(p1 - p0))
    n = max(2, int(math.ceil(chord)) + 1)
    t = np.linspace(0.0, 1.0, n)[:-1, None]
    h00 = 2 * t**3 - 3 * t**2 + 1
    h10 = t**3 - 2 * t**2 + t
    h01 = -2 * t**3 + 3 * t**2
    h11 = t**3 - t**2
    out: NDArray[np.float64] = h00 * p0 + h10 * chord * d0 + h01 * p1 + h11 * chord * d1
    return out
