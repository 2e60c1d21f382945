# Issue 11's gait-modulation targets (evaluation/seeds.py, evaluation/results.py), per commanded
# speed on the held-out `gait-modulation` suite (scenarios speed-0.045, speed-0.100, speed-0.155):
# the steady path speed within 5 % of v* (two bounds on the mean speed_error_frac), steady mean
# |p_y| <= 0.03 m, and steady J/m <= 0.9x the gait sweep's front at v*
# (0.9 * baselines.gait_sweep.best_energy_per_metre(v*, load_front("docs/gait_sweep.json")):
# 0.9 x 21.70, 40.30, 57.09 J/m).
subject: policy
targets:
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.045, at_most: 0.05}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.045, at_least: -0.05}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, scenario: speed-0.045, at_most: 0.03}
  - {metric: steady_state_energy_per_m_j, statistic: mean, scenario: speed-0.045, at_most: 19.53}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.100, at_most: 0.05}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.100, at_least: -0.05}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, scenario: speed-0.100, at_most: 0.03}
  - {metric: steady_state_energy_per_m_j, statistic: mean, scenario: speed-0.100, at_most: 36.27}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.155, at_most: 0.05}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.155, at_least: -0.05}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, scenario: speed-0.155, at_most: 0.03}
  - {metric: steady_state_energy_per_m_j, statistic: mean, scenario: speed-0.155, at_most: 51.38}
