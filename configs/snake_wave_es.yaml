# Gait-modulation track, the wave policy searched by evolution strategies (issue 11;
# docs/tasks.md#evolution-strategies-on-the-wave-policy): configs/snake_wave_ppo.yaml's PPO
# (phi_0, omega, alpha and the wave's shape: the lag delta, linear amplitude and lag tapers; a
# commanded path speed v* in 0.04-0.16 m/s, observed), then evolution strategies on the actor's
# last layer, on whole 60 s episodes that start at the path (within 0.1 m and 10 deg), so that
# the return prices the steady gait the targets measure rather than the approach.
# Evaluate as the gait track:
#   .venv/bin/python evaluate.py --run runs/snake_wave_es/latest --suite gait-modulation \
#       --episodes 20 [--baseline los-sweep]
# and aggregate seeds with python -m evaluation.seeds --targets configs/targets/snake_gait.yaml.
# STATUS: the gait track's shipped config until 2026-12-25, when snake_wave_es_integral.yaml
# replaced it (pretrained seed 0: pretrained/snake_wave_es). Five
# seeds (docs/tasks.md#the-shipped-config-ppo-then-the-search-in-one-run-five-seeds), 60
# held-out episodes each, mean over seeds [95 % t interval]:
#   v* [m/s]  speed error                path [m]                 steady J/m
#   0.045     +4.0 % [+0.5, +7.5] n.r.   0.024 [-0.024, 0.072] n.r.  22.2 [17.4, 27.0] n.r. (19.53)
#   0.100     -0.9 % [-1.6, -0.3] met    0.0087 [0.0070, 0.0104] met 33.5 [33.0, 34.0] met (36.27)
#   0.155     -1.2 % [-2.7, +0.3] met    0.011 [0.0097, 0.0116] met   53.9 [53.3, 54.6] missed (51.38)
# 5 of 9 targets; 299 of 300 episodes converge, median 29.4 s. Training: 556 s alone on 2 cores
# (PPO 295 s, the search 261 s), 13-15 min two at a time.
experiment:
  name: snake_wave_es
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
    # The steering track's observation cut (docs/learning.md) plus the command and the speed
    # it is compared with.
    observation_fields: [cross_track_error, heading_error, path_velocity, previous_action,
                         commanded_speed, filtered_path_speed]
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
