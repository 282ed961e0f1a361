"""auranav: behaviour-based potential-field navigation of AMiRo fleets on drawn line networks.

Layers (each depends only on those below it)::

    cli / scenario / viz    user-facing commands, files, pictures, video
    planning                mission planner, path and plan sequencers
    schemas                 schema controller, motor and perceptual schemas
    services                beacon and field server
    sim                     AMiRo model core and its bus driver
    bus                     messages, topics, services, actions, clocks, transports
    world                   track maps, tags, route graph, legs, built-in layouts
    fields                  potentials, grid maps, descent, path fields, HSV colouring
"""

from auranav.errors import AuranavError, UsageError

__all__ = ["AuranavError", "UsageError", "__version__"]
__version__ = "0.1.0"
