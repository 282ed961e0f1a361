"""Scenario files, the scenario runner and its metrics."""
