# The README's main job: a short PPO run (39 s on an idle 2-core machine, ~4 min beside the
# test suite) of the steering track
# (configs/snake_steer_ppo.yaml with a quarter of its steps): the agent steers lateral
# undulation with the joint offset phi_0 only, LOS's authority; then `evaluate.py` puts it beside
# LOS on the paper's lateral trials. At this budget it is learning toward LOS, not past it.
experiment:
  name: quickstart
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral                   # the paper's reference gait: alpha 30, omega 120, delta 40
    action_mode: gait
    modulate_frequency: false       # omega fixed: steering only, LOS's authority
    phi0_max_deg: 30.0              # the same saturation as LOS (phi_0,max)
    # LOS's information (p_y, theta_bar) plus the CM velocity and the last command; not the
    # gait phase nor the joint angles, with which PPO learns to swing phi_0 with the gait
    # cycle (faster, at several times the energy).
    observation_fields: [cross_track_error, heading_error, path_velocity, previous_action]
    max_episode_seconds: 60.0       # convergence takes ~20 s, the rest teaches holding the path
    start_offset_range: [0.5, 3.0]  # m, random side: the evaluation's randomized distribution
    start_heading_max_deg: 100.0
    cross_track_weight: 10.0        # 10 x |p_y| per second: holding the path outweighs progress
    out_of_band_weight: 2.0         # 2 per second outside the 0.1 m band: prices convergence time
    on_path_weight: 2.0             # up to 2 per second within ~5 cm of the path
    energy_weight: 0.05             # per J: the approach's turning costs energy
  n_envs: 64                        # one batched simulator: 64 robots cost ~4x less per step than 16
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  ppo:
    n_steps: 128                    # 64 x 128 = 8192 samples per update
    batch_size: 2048
    n_epochs: 10
    learning_rate: 3.0e-4           # 1e-3 with 2048-sample updates drifted into phi_0 chatter
    gamma: 0.99                     # 0.1 s steps: horizon ~10 s
    log_std_init: -1.0              # exploration std 0.37 (11 deg of phi_0): noise costs torque
train:
  total_timesteps: 500000
  checkpoint_interval: 250000
  eval_interval: 250000
  eval_scenarios: [lateral-parallel-0.89, lateral-parallel-1.8, lateral-toward-1.9]
  device: cpu
