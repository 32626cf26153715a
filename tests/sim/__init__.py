"""Tests of the orbital-dynamics layer of the simulation backend (visors_logic.sim)."""
