# Issue 11's gait-modulation targets against the stricter reference for a policy that also sets
# the lag delta (configs/snake_wave_ppo.yaml): as snake_gait.yaml, but steady J/m <= 0.9x the
# front of the sinusoidal gaits over every delta (docs/gait_sweep_delta.json, delta 20-90 deg:
# 0.9 x 15.41, 37.32, 57.09 J/m; 0.9 * baselines.gait_sweep.best_energy_per_metre(v*,
# load_front("docs/gait_sweep_delta.json"))).
subject: policy
targets:
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.045, at_most: 0.05}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.045, at_least: -0.05}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, scenario: speed-0.045, at_most: 0.03}
  - {metric: steady_state_energy_per_m_j, statistic: mean, scenario: speed-0.045, at_most: 13.87}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.100, at_most: 0.05}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.100, at_least: -0.05}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, scenario: speed-0.100, at_most: 0.03}
  - {metric: steady_state_energy_per_m_j, statistic: mean, scenario: speed-0.100, at_most: 33.59}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.155, at_most: 0.05}
  - {metric: speed_error_frac, statistic: mean, scenario: speed-0.155, at_least: -0.05}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean, scenario: speed-0.155, at_most: 0.03}
  - {metric: steady_state_energy_per_m_j, statistic: mean, scenario: speed-0.155, at_most: 51.38}
