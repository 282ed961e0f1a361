# The AMiRo Assembly Line (AAL): auranav's own vector description of the official layout.
# Measured from the official floor texture of the thesis's Gazebo world (5 m x 5 m, 2.5 mm/px,
# 2 cm lines) and written down here as geometry: a rounded-rectangle transit loop, two side loops
# above it (Assembly 2, Assembly 1), one below (Testing) and two dead-end spurs below (Stock 1,
# Stock 2). Every side track joins the loop through two quarter arcs of radius 0.19 m.
# Tag ids are the official ones (the Stock 1 gateway is 1002); tags sit on the centre line.
name: aal
direction: ccw
map:
  resolution: 0.0025
  origin: [0.0, 0.0]
layout:
  size: [5.0, 5.0]
  line_width: 0.02
  elements:
    # transit loop (centre line 3.901 m x 1.080 m, corner radius 0.2607 m)
    - rounded_rectangle: {min: [0.5474, 1.9647], max: [4.4484, 3.0447], corner_radius: 0.2607}

    # Assembly 2 side loop (above the top edge; forks at x 2.365 / 1.985 and 1.635 / 1.255)
    - arc: {centre: [2.365, 3.2347], radius: 0.19, start_deg: 180, end_deg: 270}
    - arc: {centre: [1.985, 3.2347], radius: 0.19, start_deg: 270, end_deg: 360}
    - line: {from: [2.175, 3.2347], to: [2.175, 3.4336]}
    - arc: {centre: [1.9988, 3.4336], radius: [0.1762, 0.1835], start_deg: 0, end_deg: 90}
    - line: {from: [1.9988, 3.6171], to: [1.6212, 3.6171]}
    - arc: {centre: [1.6212, 3.4336], radius: [0.1762, 0.1835], start_deg: 90, end_deg: 180}
    - line: {from: [1.445, 3.4336], to: [1.445, 3.2347]}
    - arc: {centre: [1.635, 3.2347], radius: 0.19, start_deg: 180, end_deg: 270}
    - arc: {centre: [1.255, 3.2347], radius: 0.19, start_deg: 270, end_deg: 360}
    - crossbar: {centre: [1.81, 3.6171], length: 0.15, angle_deg: 90}

    # Assembly 1 side loop (the Assembly 2 loop moved 1.5 m to the right)
    - arc: {centre: [3.865, 3.2347], radius: 0.19, start_deg: 180, end_deg: 270}
    - arc: {centre: [3.485, 3.2347], radius: 0.19, start_deg: 270, end_deg: 360}
    - line: {from: [3.675, 3.2347], to: [3.675, 3.4336]}
    - arc: {centre: [3.4988, 3.4336], radius: [0.1762, 0.1835], start_deg: 0, end_deg: 90}
    - line: {from: [3.4988, 3.6171], to: [3.1212, 3.6171]}
    - arc: {centre: [3.1212, 3.4336], radius: [0.1762, 0.1835], start_deg: 90, end_deg: 180}
    - line: {from: [2.945, 3.4336], to: [2.945, 3.2347]}
    - arc: {centre: [3.135, 3.2347], radius: 0.19, start_deg: 180, end_deg: 270}
    - arc: {centre: [2.755, 3.2347], radius: 0.19, start_deg: 270, end_deg: 360}
    - crossbar: {centre: [3.31, 3.6171], length: 0.15, angle_deg: 90}

    # Testing side loop (below the bottom edge; forks at x 2.457 / 2.837 and 3.593 / 3.973)
    - arc: {centre: [2.4569, 1.7747], radius: 0.19, start_deg: 0, end_deg: 90}
    - arc: {centre: [2.8369, 1.7747], radius: 0.19, start_deg: 90, end_deg: 180}
    - line: {from: [2.6469, 1.7747], to: [2.6469, 1.581]}
    - arc: {centre: [2.9211, 1.581], radius: [0.2742, 0.1835], start_deg: 180, end_deg: 270}
    - line: {from: [2.9211, 1.3975], to: [3.5085, 1.3975]}
    - arc: {centre: [3.5085, 1.581], radius: [0.2742, 0.1835], start_deg: 270, end_deg: 360}
    - line: {from: [3.7827, 1.581], to: [3.7827, 1.7747]}
    - arc: {centre: [3.5927, 1.7747], radius: 0.19, start_deg: 0, end_deg: 90}
    - arc: {centre: [3.9727, 1.7747], radius: 0.19, start_deg: 90, end_deg: 180}
    - crossbar: {centre: [3.2245, 1.3975], length: 0.15, angle_deg: 90}

    # Stock 1 spur (forks at x 1.039 / 1.419; T crossbar at the end)
    - arc: {centre: [1.0387, 1.7747], radius: 0.19, start_deg: 0, end_deg: 90}
    - arc: {centre: [1.4187, 1.7747], radius: 0.19, start_deg: 90, end_deg: 180}
    - line: {from: [1.2287, 1.7747], to: [1.2287, 1.2166]}
    - crossbar: {centre: [1.2287, 1.2166], length: 0.15, angle_deg: 0}

    # Stock 2 spur (forks at x 1.7625 / 2.1425)
    - arc: {centre: [1.7625, 1.7747], radius: 0.19, start_deg: 0, end_deg: 90}
    - arc: {centre: [2.1425, 1.7747], radius: 0.19, start_deg: 90, end_deg: 180}
    - line: {from: [1.9525, 1.7747], to: [1.9525, 1.2166]}
    - crossbar: {centre: [1.9525, 1.2166], length: 0.15, angle_deg: 0}

tags:
  # stations
  - {id: 1000, x: 1.2287, y: 1.22, station: Stock 1}
  - {id: 2000, x: 1.9525, y: 1.22, station: Stock 2}
  - {id: 100, x: 3.225, y: 1.3975, station: Testing}
  - {id: 10, x: 3.31, y: 3.6171, station: Assembly 1}
  - {id: 20, x: 1.81, y: 3.6171, station: Assembly 2}
  # forks of Stock 1 and Stock 2 (bottom edge)
  - {id: 1001, x: 1.035, y: 1.9647}
  - {id: 1002, x: 1.4175, y: 1.9647}
  - {id: 2001, x: 1.7625, y: 1.9647}
  - {id: 2002, x: 2.1425, y: 1.9647}
  # Testing: forks 101 / 104, main line inside the side loop 102 / 103
  - {id: 101, x: 2.4625, y: 1.9647}
  - {id: 102, x: 2.8325, y: 1.9647}
  - {id: 103, x: 3.5925, y: 1.9647}
  - {id: 104, x: 3.975, y: 1.9647}
  # Assembly 1: forks 11 / 14, main line 12 / 13
  - {id: 11, x: 3.8625, y: 3.0447}
  - {id: 12, x: 3.4825, y: 3.0447}
  - {id: 13, x: 3.135, y: 3.0447}
  - {id: 14, x: 2.75, y: 3.0447}
  # Assembly 2: forks 21 / 24, main line 22 / 23
  - {id: 21, x: 2.3625, y: 3.0447}
  - {id: 22, x: 1.9825, y: 3.0447}
  - {id: 23, x: 1.635, y: 3.0447}
  - {id: 24, x: 1.25, y: 3.0447}
