"""Campaigns: Monte Carlo and falsification over fault combinations (issue 11).

One module per concept:

* :mod:`.model`    campaign files (``kind: campaign``): schema, located errors, the parameter
  layout (every random draw of a run is one coordinate of a latent vector in [0, 1)^d);
* :mod:`.sampling` a run's concrete scenario from (campaign, seed, index), or from a latent vector;
* :mod:`.outcome`  a finished run as a record: outcome class, separations, CAMs, delta-v, objectives;
* :mod:`.store`    the SQLite results store (one transaction per run; resumable);
* :mod:`.executor` where runs execute: in process, a local process pool, or a Dask cluster;
* :mod:`.stats`    Wilson intervals, histograms, summary.json;
* :mod:`.report`   PNGs and one self-contained HTML page;
* :mod:`.fleet`    campaigns over seed-002 fleet scenarios (``kind: fleet`` bases): what varies,
  the runs' scenarios, outcome classes and detection / false-alarm statistics;
* :mod:`.falsify`  CMA-ES search for the run that minimises a robustness objective;
* :mod:`.command`  ``visors-logic campaign`` and ``visors-logic falsify``.
"""
