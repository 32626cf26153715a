"""Adapters that put the spec's verified logic into other simulators.

* :mod:`.member` -- one member's flight software (agent + ISL + GNC stand-ins) for any
  simulator loop that can hand it the spacecraft's inertial state once per FD period;
* :mod:`.isl` -- the inter-satellite link model, bounded by the spec's ``assumptions.yaml`` link;
* :mod:`.basilisk` -- the Basilisk module (needs ``pip install -e '.[basilisk]'``).
"""
