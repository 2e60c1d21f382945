"""Scenario rollouts, metrics and reports: learned policies beside the papers' controllers."""
