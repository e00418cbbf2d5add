"""Sweep results -> tidy episodes -> per-(task, method) statistics -> Markdown/CSV tables, in three rooms:
`loading` (rows -> one typed DataFrame), `statistics` (its groups' summaries) and `formatting`
(Markdown and CSV); their names are importable from here.

Conventions (shared by every output of :mod:`mppi_torch.analysis`):

* **Undefined values** (the std of one value, a bootstrap CI of one value, the mean steps over
  successes when there are none, a metric missing from a crashed run's row) are ``NaN`` in the
  in-memory DataFrames only. They are never written as ``NaN``: CSV cells are left empty and
  Markdown cells show ``-`` (a mean whose std is undefined is printed without the ``± ...`` part).
* **Standard deviations** use ``ddof=1`` (sample std) when n > 1 and are undefined for n = 1.
  ``summarize(..., ddof=0)`` gives the population std instead; the paper's Tables II/III appear
  to use it: with 5 trials and failures at 4000 steps, the smallest sample std that stairs
  LinearInterp-w10 (60 %, mean 2817.2) can have is 1079.7 > the reported 1032.3; likewise big-box
  Bezier-cp4 1461.3 > 1323.5, CubicSpline-k8 1491.2 > 1379.3, LinearInterp-w10 1607.2 > 1461.0,
  while the population std fits all of them. The paper's walking table (Table I) is not
  cap-consistent at all (Normal 60 % with mean 1358.0 needs 2 failures summing < 6790 - 3 steps),
  so there failures evidently count at the step they ended: ``steps="recorded"`` in
  :func:`format_table` reproduces that convention.
* **Success CI**: Wilson score interval, 95 %, in percent (``scipy.stats.binomtest(...).proportion_ci``).
* **Steps CIs / time CIs**: percentile bootstrap (``scipy.stats.bootstrap``, ``n_boot`` resamples) of the mean over episodes,
  95 %. Each (task, method) group draws from its own ``np.random.Generator`` seeded from
  ``(seed, task, method)``, so a group's CI does not depend on which other groups are present.
* **Steps**: ``steps_success_*`` is over successful episodes only; ``steps_capped_*`` counts every
  failure at the cap (``cap`` or the row's ``max_steps``) and clips successes to it — the paper's
  "Steps to Goal" for timeouts (e.g. Normal 0 % -> 4000 ± 0); a row without ``max_steps`` (a crash)
  uses the largest ``max_steps`` of the frame; ``steps_recorded_*`` is over the
  recorded ``steps_to_goal`` of all episodes (a fall counts at the step it fell).
* **Time**: ``ms_mean`` is the plain mean over episodes of ``ms_per_iter_mean``; ``ms_std`` is the
  pooled per-iteration std over all iterations of the group (each episode weighted by its
  ``steps_run``), because the paper reports the spread of single iterations, not of episode
  means: ``sqrt(sum w_i (s_i^2 + m_i^2) / sum w_i - M_w^2)`` with ``M_w`` the steps-weighted mean
  (equal to ``ms_mean`` when all episodes ran equally long; using the weighted mean keeps the
  formula an exact pooled variance). Each episode's ``s_i`` is taken as a population std over its
  iterations. If any episode lacks ``steps_run`` the group falls back to equal weights.
* Crashed runs (``failure_reason == "error"``) count as failed episodes; ``errors`` counts them.
"""

from __future__ import annotations

from __future__ import annotations

from .loading import (  # noqa: F401
    DEFAULTS_OF_LATER_SETTINGS, EPISODE_COLUMNS, EPISODE_IDENTITY, FLOAT_COLUMNS, INT_COLUMNS, METHOD_ORDER, STR_COLUMNS, TASK_ORDER, TASK_TITLES, _SWEEP_INDEX, _as_bool, _contact_solref_from_config, _drop_repeated_episodes, _normalise_failure_reason, _read_rows, find_results, load_runs,
)
from .statistics import (  # noqa: F401
    CONTROLLER_SETTINGS, SUMMARY_COLUMNS, _Z95, _col, _group_rng, _mean_std, _natural_key, _summarize_group, bootstrap_mean_ci, label_setting_variants, ordered, pooled_iteration_std, summarize, sweep_settings, wilson_interval,
)
from .formatting import (  # noqa: F401
    MISSING, _ci, _fmt, _fmt_pct, _pm, format_table, format_tables, timing_notes, to_csv_text, version_notes, write_csv,
)
