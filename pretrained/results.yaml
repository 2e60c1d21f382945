# The runs `python -m evaluation.results` evaluates (schema: evaluation/README.md), each on its
# suite against its baselines, with issue 11's targets; it writes docs/results.md and README.md's
# results section. Paths are relative to this file's folder.
columns:
  - {metric: convergence_time_s, statistic: median}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean}
  - {metric: energy_per_m_j, statistic: mean}
  - {metric: time_to_finish_s, statistic: mean}          # batoid courses
  - {metric: mean_corner_overshoot_m, statistic: mean}   # batoid courses
runs:
  snake_steer_ppo:                  # steering track: PPO sets phi_0 only (LOS's authority)
    suite: randomized               # held-out random starts, 0.5-3 m, headings within +-100 deg
    baselines: [los, ../baselines/tuned/steering/los-tuned.json]
    targets: ../configs/targets/snake_steer.yaml   # evaluation/seeds.py's targets file
  snake_steer_residual_ppo:         # steering track: PPO corrects tuned LOS's phi_0 (same authority)
    suite: randomized
    baselines: [los, ../baselines/tuned/steering/los-tuned.json]
    targets: ../configs/targets/snake_steer.yaml
  snake_current_ppo:                # current track: the steering policy trained in currents
    suite: randomized-current       # held-out random starts in 0.05-0.07 m/s cross currents
    baselines: [ilos, ../baselines/tuned/current/ilos-tuned.json]
    targets: ../configs/targets/snake_current.yaml
  snake_current_residual_ppo:       # current track: PPO corrects tuned ILOS's phi_0 (same authority)
    suite: randomized-current
    baselines: [ilos, ../baselines/tuned/current/ilos-tuned.json]
    targets: ../configs/targets/snake_current.yaml
  snake_gait_ppo:                   # gait modulation: PPO sets phi_0, omega, alpha to hold v*
    suite: gait-modulation          # held-out random starts at v* = 0.045, 0.100, 0.155 m/s
    baselines: [los-sweep]          # LOS on the gait sweep's cheapest gait for v*
    targets: ../configs/targets/snake_gait.yaml
  snake_wave_es:                    # gait modulation: the wave policy, its last layer searched by ES
    suite: gait-modulation
    baselines: [los-sweep]
    targets: ../configs/targets/snake_gait.yaml
  snake_wave_es_integral:           # gait modulation: the same, with the speed error's integral observed
    suite: gait-modulation
    baselines: [los-sweep]
    targets: ../configs/targets/snake_gait.yaml
  batoid_sensing_ppo:               # batoid under sensing: the policy and LQR see the EKF estimate
    suite: courses-sensing          # line, square, zigzag with sensors and actuator errors on
    baselines: [lqr]
    targets: ../configs/targets/batoid_sensing.yaml
  batoid_sensing_residual_ppo:      # the same task: the policy's action is a correction to LQR's
    suite: courses-sensing
    baselines: [lqr, ../baselines/tuned/sensing/lqr-tuned.json]
    targets: ../configs/targets/batoid_sensing.yaml
  batoid_sensing_residual_tuned_ppo:  # the same correction, to the LQR with tuned gains
    suite: courses-sensing
    baselines: [lqr, ../baselines/tuned/sensing/lqr-tuned.json]
    targets: ../configs/targets/batoid_sensing.yaml
