# SAC on the same gait-modulation task as snake_ppo.yaml (lateral undulation; phi_0 and omega).
experiment:
  name: snake_sac
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral
    action_mode: gait
    modulate_frequency: true
    control_period: 0.1
    max_episode_seconds: 60.0
    start_offset_range: [0.0, 2.5]
    start_heading_max_deg: 100.0
    random_current_max: 0.03
  n_envs: 4                         # off-policy: few envs, one gradient step per env step each
  vectorization: native
  normalize:
    observation: true
    reward: false                   # SAC's entropy tuning prefers the raw reward scale
algo:
  name: sac
  net_arch: [256, 256]              # SB3's default for SAC
  sac:
    learning_rate: 3.0e-4
    buffer_size: 300000             # ~8 h of simulated swimming
    learning_starts: 5000
    batch_size: 256
    tau: 0.005
    gamma: 0.995
    train_freq: 1
    gradient_steps: 4               # = n_envs: one update per collected sample
    ent_coef: auto
train:
  total_timesteps: 300000           # SAC is sample-efficient but ~4x slower per step here
  checkpoint_interval: 50000
  eval_interval: 25000
  eval_scenarios: null
  device: cpu
