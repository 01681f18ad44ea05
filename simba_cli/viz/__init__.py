"""Plots of problems and plans (matplotlib, headless)."""

from simba_cli.viz.plot import draw_problem, plot_problem, region_roles

__all__ = ["draw_problem", "plot_problem", "region_roles"]
