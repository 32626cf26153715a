"""The innovation monitor raises no false alarm on a remote near the pole of the AFF frame.

Eq. 7's azimuth is singular with the remote straight above or below the observer. The case is
a remote 1.1 m off the pole of a 106.5 m baseline (elevation 89.4 deg), as in a 16-member
layout whose clean run flagged a healthy member: from the 5 cm prior the linearised update was
overconfident, the next innovation's NIS was about 110-140 against a window-mean threshold of
about 10, and that one outlier flagged a member that is healthy. Four members, free dynamics,
no fault, 20 minutes, several seeds: no alarm may come.
"""
from __future__ import annotations

import numpy as np
import pytest

from visors_logic.fleet.sim import FleetConfig, run

REFS = np.array([[0.0, 0.0, 0.0], [0.94, -0.64, 106.5], [60.0, 20.0, -30.0], [-50.0, 40.0, 20.0]])


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_no_false_alarm_with_a_remote_near_the_pole(seed):
    cfg = FleetConfig(n=4, dim=3, duration_s=1200, tick_s=4.0, seed=seed, formation=REFS,
                      architecture="switched", weighting="identity", schedule="round_robin")
    res = run(cfg)
    assert res.summary()["false_alarms"] == 0
    assert not np.isfinite(res.monitor.nis_first).any()  # not even a transient innovation alarm
    # the geometry is the one meant: member 1 within 1.5 m of member 0's pole
    rel = REFS[1] - REFS[0]
    assert np.hypot(rel[0], rel[1]) < 1.5 and abs(rel[2]) > 100
