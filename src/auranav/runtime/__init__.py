"""The distributed runtime: components as processes over zenoh, launch files, faults, orders.

Modules: :mod:`~auranav.runtime.processes` (child processes), :mod:`~auranav.runtime.node`
(one component as a process), :mod:`~auranav.runtime.launch_file` and
:mod:`~auranav.runtime.launcher` (a fleet from one file), :mod:`~auranav.runtime.order_store`
(orders that survive a restart of the mission planner).
"""
