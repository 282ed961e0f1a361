"""Mission planner, path sequencer and plan sequencer (the deliberative layers of AuRA)."""
