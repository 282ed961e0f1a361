"""The AMiRo simulator: model core (no bus) and the driver that puts it on the bus."""
