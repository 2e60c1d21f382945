# Gait-modulation track with the wave's shape (issue 11; docs/tasks.md#learned-wave-shapes): as
# configs/snake_gait_ppo.yaml (phi_0, omega, alpha; a commanded path speed v* in 0.04-0.16 m/s,
# observed), plus three actions that shape the travelling wave: the lag delta (20-90 deg) and
# linear tail-to-head tapers of the amplitudes (+-15 deg) and of the lags (+-30 deg), with the
# gait actions low-pass filtered over 1 s. What such waves can reach open loop:
# python -m baselines.gait_optimize --family tapered (docs/gait_optimize_tapered.json: 13.9, 31.4,
# 54.3 J/m at 0.045, 0.100, 0.155 m/s; the best sinusoidal gait off the grids, --family
# sinusoidal: 13.9, 36.3, 55.3 J/m).
# Evaluate as the gait track:
#   .venv/bin/python evaluate.py --run runs/snake_wave_ppo/latest --suite gait-modulation \
#       --episodes 20 [--baseline los-sweep]
# and aggregate seeds with python -m evaluation.seeds --targets configs/targets/snake_gait.yaml
# (0.9x the delta 40 deg front) or configs/targets/snake_gait_every_delta.yaml (0.9x the
# every-delta front).
# STATUS: an experiment, not the gait track's policy (docs/tasks.md#learned-wave-shapes). Five
# seeds (2M steps, 424 s each, two at a time on 2 cores), 60 held-out episodes each, mean over
# seeds [95 % t interval]:
#   v* [m/s]  speed error                path [m]               steady J/m
#   0.045     -7.6 % [-14.8, -0.4] n.r.  0.073 [0.013, 0.133]   23.0 [21.3, 24.6] missed
#   0.100     -4.4 % [-6.8, -2.0] n.r.   0.0089 [0.007, 0.011]  34.2 [32.9, 35.5] met (36.27)
#   0.155     -0.2 % [-1.4, +1.0] met    0.0124 [0.012, 0.013]  56.2 [53.7, 58.6] missed
# At 0.100 m/s it swims at 0.0956 m/s, where the best sinusoidal gait off the grids costs 34.6
# J/m: the saving over the front is the speed given up and a better sinusoidal gait, not the
# wave's shape; 97 % of the episodes converge (the gait policy: all).
# Evolution strategies on its last layer (python -m agents.evolution --run RUN --out ES_RUN
# --generations 60 --population 32 --episodes 8 --sigma 0.01 --learning-rate 0.003; five seeds,
# docs/tasks.md#evolution-strategies-on-the-wave-policy): every episode
# converges, median 18.9 s (PPO alone 41.9 s); 0.100 m/s: -1.6 %, 34.8 J/m (n.r.); 0.045 m/s:
# +7.2 % (n.r.), 23.7 J/m; 0.155 m/s: 54.7 J/m (missed).
# Searched on starts at the path (--env "start_offset_range=[0.0, 0.1]" --env
# start_heading_max_deg=10, 40 generations; five seeds): speed and path met at all three speeds,
# energy met at 0.100 m/s (34.1 [33.4, 34.8] J/m), not resolved at 0.045, missed at 0.155 (the
# search's seed 0 for all five). Shipped as configs/snake_wave_es.yaml, a seed per search.
experiment:
  name: snake_wave_ppo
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
