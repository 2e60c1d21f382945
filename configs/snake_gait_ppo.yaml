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
# STATUS: NOT at the targets. Speed weight 200 (was 50, which swam 3-28 % below v*); five seeds
# (2M steps, 180-320 s each on the shared 2 cores), each on the gait-modulation suite with
# --episodes 20, aggregated by python -m evaluation.seeds --targets configs/targets/snake_gait.yaml
# (mean over seeds [95 % t interval]; docs/tasks.md#gait-modulation-policy-why-it-swam-slow-the-screening-five-seeds):
#   v* [m/s]   speed error              steady |p_y| [m]    steady J/m (target, los-sweep)
#   0.045      -5.8 % [-32, +21]        1.29 [-0.16, 2.73]  164 [-227, 555] (19.5, 21.7)
#   0.100      -2.4 % [-8.0, +3.2]      0.76 [-0.83, 2.36]  71.1 [-8.3, 151] (36.3, 39.8)
#   0.155      -1.3 % [-2.5, -0.04] met 0.31 [-0.24, 0.85]  66.9 [53.9, 80.0] missed (51.4, 57.0)
# It holds v* within 1.2 % at 0.1 and 0.155 m/s in four seeds of five, but only seed 0
# (pretrained/snake_gait_ppo: -5.9/-0.8/-0.7 %, 0.088/0.010/0.060 m, 20.0/36.2/62.9 J/m,
# converged 15, 20, 20 of 20) converges at every speed: seeds 1-4 swim parallel to the path at
# v*; 31 % of the 300 episodes converge (speed weight 50, five seeds: 73 %, but within 5 % of v*
# in 5 of 15 seed-speeds against 9 of 15). Energy <= 0.9x the front: only seed 0 at 0.1 m/s
# (0.90x); the policy's steady gaits are the front's own sinusoidal gaits.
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
