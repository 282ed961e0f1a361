# A second built-in layout, so nothing is tuned to the AAL alone: a stadium-shaped transit loop
# (two straights, two semicircles of radius 0.6 m) driven clockwise, a side loop above the top
# straight (Depot) and two dead-end spurs below the bottom straight (Dock, Charger). Forks are
# quarter arcs of radius 0.15 m; every fork carries a tag at its tangent point.
name: oval
direction: cw
map:
  resolution: 0.0025
  origin: [0.0, 0.0]
layout:
  size: [4.0, 3.0]
  line_width: 0.02
  elements:
    # transit loop
    - line: {from: [1.2, 0.9], to: [2.8, 0.9]}
    - arc: {centre: [2.8, 1.5], radius: 0.6, start_deg: 270, end_deg: 450}
    - line: {from: [2.8, 2.1], to: [1.2, 2.1]}
    - arc: {centre: [1.2, 1.5], radius: 0.6, start_deg: 90, end_deg: 270}
    # Depot side loop (above the top straight; stems at x 1.6 and 2.4)
    - arc: {centre: [1.45, 2.25], radius: 0.15, start_deg: 270, end_deg: 360}
    - arc: {centre: [1.75, 2.25], radius: 0.15, start_deg: 180, end_deg: 270}
    - line: {from: [1.6, 2.25], to: [1.6, 2.4]}
    - arc: {centre: [1.75, 2.4], radius: 0.15, start_deg: 90, end_deg: 180}
    - line: {from: [1.75, 2.55], to: [2.25, 2.55]}
    - arc: {centre: [2.25, 2.4], radius: 0.15, start_deg: 0, end_deg: 90}
    - line: {from: [2.4, 2.4], to: [2.4, 2.25]}
    - arc: {centre: [2.25, 2.25], radius: 0.15, start_deg: 270, end_deg: 360}
    - arc: {centre: [2.55, 2.25], radius: 0.15, start_deg: 180, end_deg: 270}
    - crossbar: {centre: [2.0, 2.55], length: 0.15, angle_deg: 90}
    # Dock spur (below the bottom straight at x 2.0)
    - arc: {centre: [1.85, 0.75], radius: 0.15, start_deg: 0, end_deg: 90}
    - arc: {centre: [2.15, 0.75], radius: 0.15, start_deg: 90, end_deg: 180}
    - line: {from: [2.0, 0.75], to: [2.0, 0.35]}
    - crossbar: {centre: [2.0, 0.35], length: 0.15, angle_deg: 0}
    # Charger spur (below the bottom straight at x 2.55)
    - arc: {centre: [2.4, 0.75], radius: 0.15, start_deg: 0, end_deg: 90}
    - arc: {centre: [2.7, 0.75], radius: 0.15, start_deg: 90, end_deg: 180}
    - line: {from: [2.55, 0.75], to: [2.55, 0.45]}
    - crossbar: {centre: [2.55, 0.45], length: 0.15, angle_deg: 0}
tags:
  - {id: 30, x: 2.0, y: 2.55, station: Depot}
  - {id: 40, x: 2.0, y: 0.355, station: Dock}
  - {id: 50, x: 2.55, y: 0.455, station: Charger}
  - {id: 31, x: 1.45, y: 2.1}
  - {id: 32, x: 1.75, y: 2.1}
  - {id: 33, x: 2.25, y: 2.1}
  - {id: 34, x: 2.55, y: 2.1}
  - {id: 41, x: 1.85, y: 0.9}
  - {id: 42, x: 2.15, y: 0.9}
  - {id: 51, x: 2.4, y: 0.9}
  - {id: 52, x: 2.7, y: 0.9}
  - {id: 60, x: 3.4, y: 1.5}
  - {id: 61, x: 0.6, y: 1.5}
