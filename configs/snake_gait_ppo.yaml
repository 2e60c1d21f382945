# Gait-modulation track (issue 11; docs/tasks.md#gait-modulation): PPO sets the joint offset
# phi_0, the frequency omega and the amplitude alpha of lateral undulation (delta 40 deg) to hold
# a commanded path speed v* (drawn per episode in 0.04-0.16 m/s, observed) with the least energy
# while it follows the path from random starts. The classical answer is the best sinusoidal gait
# for v* with LOS steering: python -m baselines.gait_sweep (front in docs/gait_sweep.json: best
# 21.7, 40.3, 57.1 J/m at 0.045, 0.100, 0.155 m/s).
# Evaluate (held-out random starts at the three commanded speeds, 20 episodes each):
#   .venv/bin/python evaluate.py --run runs/snake_gait_ppo/latest --suite gait-modulation \
#       --episodes 20 [--baseline los-sweep]
# (los-sweep: LOS with the sweep's cheapest gait for v*, the classical answer on the same starts;
# 5 episodes per speed: speed within 0.5 %, steady 21.7, 39.8, 57.0 J/m, docs/controllers.md)
# and read per speed speed_error_frac, steady_state_mean_abs_cross_track_m and
# steady_state_energy_per_m_j (against baselines.gait_sweep.best_energy_per_metre(v*, front)).
# Targets: abs(speed_error_frac) <= 0.05, steady mean |p_y| <= 0.03 m, steady J/m <= 0.9x the
# front's (<= 19.5, 36.3, 51.4 J/m).
# STATUS: NOT at the energy targets; speed and path held, every episode converges. A
# mirror-symmetric policy (algo.mirror_symmetric, docs/envs.md#mirror-symmetry; before it only
# 31 % of the five seeds' episodes converged: seeds 1-4 swam parallel to the path). Five seeds
# (2M steps, 353-456 s each on 2 cores shared with 2-3 other jobs), each on the gait-modulation
# suite with --episodes 20, aggregated by python -m evaluation.seeds --targets
# configs/targets/snake_gait.yaml (mean over seeds [95 % t interval];
# docs/tasks.md#the-mirror-symmetric-policy-five-seeds):
#   v* [m/s]   speed error                  steady |p_y| [m]       steady J/m (target, los-sweep)
#   0.045      -6.1 % [-9.8, -2.4] n.r.     0.0077 [0.003, 0.013]  27.8 [22.1, 33.4] missed (19.5, 21.7)
#   0.100      -2.5 % [-4.5, -0.5] met      0.0065 [0.006, 0.007]  38.7 [36.5, 41.0] missed (36.3, 39.8)
#   0.155      -1.3 % [-3.0, +0.3] met      0.0106 [0.010, 0.011]  56.4 [55.2, 57.6] missed (51.4, 57.0)
# 300 of 300 episodes converge (median 22.2 s; LOS at the paper gait 23.6 s). Energy <= 0.9x the
# front is out of reach for this action space: the policy's steady gaits are the front's own
# constant sinusoidal gaits (0.96-0.99x at 0.1 and 0.155 m/s, 1.28x at 0.045 m/s, where it also
# swims 3-9 % slow). pretrained/snake_gait_ppo is seed 0.
experiment:
  name: snake_gait_ppo
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral                      # RAM (17) with g = 1; delta stays at 40 deg
    action_mode: gait
    phi0_max_deg: 30.0                 # LOS's saturation
    modulate_frequency: true
    omega_range_deg_s: [60.0, 180.0]   # the gait sweep's omega grid
    modulate_amplitude: true           # needed below 0.072 m/s (alpha 30 at omega 60)
    alpha_range_deg: [15.0, 45.0]      # the gait sweep's alpha grid
    commanded_speed_range: [0.04, 0.16]  # m/s, covers the three evaluation speeds
    max_episode_seconds: 60.0
    start_offset_range: [0.5, 3.0]     # m, random side: the gait suite's start distribution
    start_heading_max_deg: 100.0
    progress_weight: 0.0               # the speed term replaces it (progress pays going fast)
    speed_weight: 200.0                # 1 cm/s of speed error costs 2 per second (50: 3-28 % slow)
    cross_track_weight: 10.0           # as the steering track: hold the path
    energy_weight: 0.1                 # 10 % of 40 J/m at 0.1 m/s is 0.04 per second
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
