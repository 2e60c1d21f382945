# Issue 11's steering-track targets, read by `python -m evaluation.seeds --targets` over the
# evaluations of every training seed on the held-out `randomized` suite (evaluation/seeds.py).
subject: policy
targets:
  - {metric: converged, statistic: mean, at_least: 1.0}              # converges in every episode
  - {metric: convergence_time_s, statistic: median, relative_to: los, at_most: 0.75}
  - {metric: convergence_time_s, statistic: median, relative_to: los-tuned, at_most: 1.0}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, at_most: 0.02}
  - {metric: energy_per_m_j, statistic: mean, relative_to: los, at_most: 1.05}
