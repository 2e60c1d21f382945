# Issue 11's current-track targets (evaluation/seeds.py, evaluation/results.py), on the held-out
# `randomized-current` suite (0.05-0.07 m/s cross currents).
subject: policy
targets:
  - {metric: converged, statistic: mean, at_least: 1.0}              # converges in every episode
  - {metric: convergence_time_s, statistic: median, relative_to: ilos, at_most: 0.5}
  - {metric: convergence_time_s, statistic: median, relative_to: ilos-tuned, at_most: 1.0}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, at_most: 0.02}
