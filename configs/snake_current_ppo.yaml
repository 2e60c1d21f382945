# Current track (issue 11): the steering track's policy (phi_0 only, LOS's authority and
# information plus the CM velocity, which shows the drift) trained in random constant currents
# up to 0.08 m/s, compared with integral LOS (paper gains, and the gains tuned for cross
# currents in baselines/tuned/current/) on held-out random starts in 0.05-0.07 m/s cross
# currents:
#   .venv/bin/python evaluate.py --run runs/snake_current_ppo/latest --suite randomized-current \
#       --baseline ilos --episodes 20
# Targets: converges in every episode, median convergence <= 0.5x paper-gain ILOS (and below
# tuned ILOS), steady mean |p_y| <= 0.02 m.
# STATUS: NOT at the targets; one seed (pretrained/snake_current_ppo, 2M steps, 674 s on shared
# cores), 200 held-out episodes (docs/results.md): converges in 58 % (paper ILOS 100 %), median
# convergence 47.2 s (paper ILOS 64.6 s, tuned ILOS 22.1 s), steady mean |p_y| 0.49 m (ILOS
# 0.019 m): in some right-side currents it settles ~0.5 m off the path -- a memoryless policy
# has no integral action, and it uses the drift it sees in the CM velocity for some currents
# only. Tried: training currents up to 0.1 m/s for 3M steps, with cross-track weight 10 or 20:
# worse (30-episode check: most scenarios 1.4-2.9 m off). Next: a recurrent or frame-stacked
# observation, training currents concentrated on 0.05-0.07 m/s cross.
experiment:
  name: snake_current_ppo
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
    random_current_max: 0.08        # m/s, uniform magnitude and direction per episode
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
  total_timesteps: 2000000
  checkpoint_interval: 500000
  eval_interval: 10000000           # no periodic evaluation (the end-of-run one still runs):
  eval_scenarios: [lateral-parallel-1.8]  # evaluate.py --suite randomized-current is the measure
  device: cpu
