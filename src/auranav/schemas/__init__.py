"""The schema controller, motor schemas and perceptual schemas of the AuRA reactive layer."""
