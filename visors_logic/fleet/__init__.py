"""Fleets of N spacecraft: seed 002 (McLoughlin & Campbell, "Precision Formation Keeping at L2
Using the Autonomous Formation Flying Sensor") - CRTBP truth about L2 (:mod:`.crtbp`, Eq. 1),
the double-integrator relative model (:mod:`.relative`, Eqs. 2-4), AFF measurements
(:mod:`.aff`, Eqs. 6-7), the per-member extended information filter (:mod:`.filter`,
Eqs. 8-12), the information-weighted virtual centre (:mod:`.centre`, Eqs. 13-20), the
thrust-limited controller (:mod:`.control`), periodic sensor scheduling (:mod:`.schedule`,
Eqs. 21-24), the closed loop (:mod:`.sim`), a monitor for the fault the paper cannot detect
(:mod:`.monitor`), every member's spec logic in the loop (:mod:`.logic`: one runtime Agent per
member), and scenarios as data (:mod:`.scenario`, ``scenarios/aff/``).
"""
