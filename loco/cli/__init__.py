"""Subcommands of ``mp-ompl`` that run planner, controllers and simulator together."""
