# Issue 12's targets for the learned policy under sensing (sensors, EKF and actuator errors
# on), read by `python -m evaluation.seeds --targets` over the evaluations of every training
# seed on the held-out `courses-sensing` and `randomized-sensing` suites (evaluation/seeds.py;
# docs/sensing.md#learning-under-sensing). lqr is LQR on the estimate.
subject: policy
targets:
  - {metric: completed, statistic: mean, at_least: 1.0}              # every course, every episode
  - {metric: mean_corner_overshoot_m, statistic: mean, relative_to: lqr, at_most: 0.5}
  - {metric: energy_per_m_j, statistic: mean, relative_to: lqr, at_most: 0.9}
  - {metric: time_to_finish_s, statistic: mean, relative_to: lqr, at_most: 1.0}  # finished runs
