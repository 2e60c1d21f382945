# Issue 12's relative targets against the LQR with tuned gains (baselines/tuned/sensing/,
# docs/controllers.md#batoid-under-sensing-lqr) instead of the thesis's gains: the comparison
# with tuned gains the project makes for every baseline. Read by `python -m evaluation.seeds
# --targets` with the tuned LQR's evaluation of the same episodes as `--reference`
# (evaluate.py --controller lqr --gains baselines/tuned/sensing/lqr-tuned.json --no-baseline).
subject: policy
targets:
  - {metric: mean_corner_overshoot_m, statistic: mean, relative_to: lqr-tuned, at_most: 0.5}
  - {metric: energy_per_m_j, statistic: mean, relative_to: lqr-tuned, at_most: 0.9}
  - {metric: time_to_finish_s, statistic: mean, relative_to: lqr-tuned, at_most: 1.0}  # finished runs
