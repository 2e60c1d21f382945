# The runs `python -m evaluation.results` evaluates (schema: evaluation/README.md), each on its
# suite against its baselines, with issue 11's targets; it writes docs/results.md and README.md's
# results section. Paths are relative to this file's folder.
columns:
  - {metric: convergence_time_s, statistic: median}
  - {metric: steady_state_mean_abs_cross_track_m, statistic: mean}
  - {metric: energy_per_m_j, statistic: mean}
runs:
  snake_steer_ppo:                  # steering track: PPO sets phi_0 only (LOS's authority)
    suite: randomized               # held-out random starts, 0.5-3 m, headings within +-100 deg
    baselines: [los, ../baselines/tuned/steering/los-tuned.json]
    targets: ../configs/targets/snake_steer.yaml   # evaluation/seeds.py's targets file
