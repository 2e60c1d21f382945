# Gait-modulation track, shipped: the wave search with the speed error's integral observed
# (issue 11; docs/tasks.md#with-the-speed-errors-integral-observed-five-seeds):
# configs/snake_wave_es.yaml with one more observation field, speed_error_integral (the
# relative speed error (v_f - v*) / v* integrated near the path, bounded at 2 s; docs/envs.md),
# so that the policy has feedback on the last per cent of speed at every v*, where the search
# alone swims 3-10 % fast at 0.045 m/s
# (docs/tasks.md#at-0045-ms-the-reward-wants-v-the-search-does-not-get-there-screens-not-kept).
# Evaluate as the gait track:
#   .venv/bin/python evaluate.py --run runs/snake_wave_es_integral/latest --suite gait-modulation \
#       --episodes 20 [--baseline los-sweep]
# and aggregate seeds with python -m evaluation.seeds --targets configs/targets/snake_gait.yaml.
# STATUS: the gait track's shipped config (pretrained seed 0: pretrained/snake_wave_es_integral).
# Since 2026-12-25 its search prices energy per metre of commanded travel (energy_reference_speed
# 0.1 in evolution.env; PPO unchanged). Training: 505 s alone on 2 cores (PPO 244 s, the search 261 s). 60 held-out episodes each, mean over
# seeds [95 % t interval]
# (docs/tasks.md#energy-priced-per-metre-of-commanded-travel-in-the-search-five-seeds-shipped):
#   v* [m/s]  speed error               path [m]                  steady J/m
#   0.045     -0.0 % [-0.2, +0.1] met   0.010 [0.001, 0.020] met   18.0 [16.7, 19.3] met (19.53)
#   0.100     -0.0 % [-0.1, +0.0] met   0.008 met                  33.1 [32.0, 34.2] met (36.27)
#   0.155     -0.2 % [-0.4, +0.0] met   0.010 met                  56.8 [53.8, 59.8] missed (51.38)
# 8 of 9 targets; all 300 episodes converge. Priced per joule in the search (the config until
# then): 7 of 9, 0.045 m/s energy 18.9 [17.3, 20.4] not resolved
# (docs/tasks.md#with-the-speed-errors-integral-observed-five-seeds); twice that price per joule
# meets 0.045 m/s's energy and loses 0.155 m/s's speed
# (docs/tasks.md#a-higher-energy-price-in-the-search-with-the-integral-observed-five-seeds-each-not-kept).
experiment:
  name: snake_wave_es_integral
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral                      # RAM (17) with g = 1, delta 40 deg at the start
    action_mode: gait
    phi0_max_deg: 30.0                 # LOS's saturation
    modulate_frequency: true
    omega_range_deg_s: [60.0, 180.0]   # the gait sweep's omega grid
    modulate_amplitude: true           # needed below 0.072 m/s (alpha 30 at omega 60)
    modulate_wave: true                # delta and linear amplitude and lag tapers (docs/tasks.md#learned-wave-shapes)
    alpha_range_deg: [15.0, 45.0]      # the gait sweep's alpha grid
    commanded_speed_range: [0.04, 0.16]  # m/s, covers the three evaluation speeds
    max_episode_seconds: 60.0
    start_offset_range: [0.5, 3.0]     # m, random side: the gait suite's start distribution
    start_heading_max_deg: 100.0
    progress_weight: 0.0               # the speed term replaces it (progress pays going fast)
    speed_weight: 200.0                # 1 cm/s of speed error costs 2 per second (50: 3-28 % slow)
    cross_track_weight: 10.0           # as the steering track: hold the path
    energy_weight: 0.6                 # 6x the gait track's (0.1, 0.3: the tapers unused)
    gait_time_constant: 1.0            # s: the gait actions low-pass filtered (exploration noise smoothed)
    out_of_band_weight: 2.0            # as the steering track: prices convergence time
    on_path_weight: 2.0                # as the steering track: steep within ~5 cm of the path
    # The steering track's observation cut (docs/learning.md) plus the command, the speed it
    # is compared with and the speed error's integral (held within speed_integral_limit, 2 s).
    observation_fields: [cross_track_error, heading_error, path_velocity, previous_action,
                         commanded_speed, filtered_path_speed, speed_error_integral]
  n_envs: 64
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  mirror_symmetric: true               # the task's reflection about the path built in
  ppo:
    n_steps: 128                       # 64 x 128 = 8192 samples per update (docs/learning.md)
    batch_size: 2048
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.99
    log_std_init: -1.0
train:
  total_timesteps: 2000000
  checkpoint_interval: 100000
  eval_interval: 1000000               # no periodic evaluation (the end-of-run one still runs):
  eval_scenarios: [lateral-parallel-1.8]  # evaluate.py --suite gait-modulation is the measure
  device: cpu
evolution:                             # after PPO: ES on the actor's last layer (agents/evolution.py)
  generations: 40
  population: 32                       # 16 antithetic pairs
  episodes: 8                          # start seeds per generation, shared by every candidate
  sigma: 0.01
  learning_rate: 0.003
  env:                                 # the search's episodes start at the path
    start_offset_range: [0.0, 0.1]
    start_heading_max_deg: 10.0
    energy_reference_speed: 0.1        # energy priced per metre of commanded travel, as at 0.1 m/s
