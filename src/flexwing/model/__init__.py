"""Data only: the analysis case and its parts (no numerics)."""

from flexwing.model.case import Aero, Case, Damping, Flight, PointLoad, Section, Solver, Store, Wing

__all__ = ["Aero", "Case", "Damping", "Flight", "PointLoad", "Section", "Solver", "Store", "Wing"]
