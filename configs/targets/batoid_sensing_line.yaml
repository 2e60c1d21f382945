# Issue 12's straight-line criterion under sensing, read by `python -m evaluation.seeds
# --targets` over the evaluations of every training seed on the held-out
# `line-headings-sensing` suite (line from 1 m off at +45 and -45 deg). The steady-state
# window is the last 30 s (the last half of episodes shorter than 60 s).
subject: policy
targets:
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, at_most: 0.1}
  - {metric: completed, statistic: mean, at_least: 1.0}
