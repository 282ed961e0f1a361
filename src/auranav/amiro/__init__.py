"""Facts about the AMiRo robot shared by the simulator and the schemas (sensor responses)."""
