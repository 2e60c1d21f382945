# SAC on the same batoid waypoint task as batoid_ppo.yaml (gait modulation, random courses).
experiment:
  name: batoid_sac
  seed: 0
env:
  id: BatoidWaypoint-v0
  kwargs:
    course: random
    action_mode: gait
    control_period: 0.25
    max_episode_seconds: 120.0
    start_offset_range: [0.5, 1.5]
    start_heading_max_deg: 60.0
    energy_weight: 0.01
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
    buffer_size: 300000             # the whole run: 300k samples
    learning_starts: 5000
    batch_size: 256
    tau: 0.005
    gamma: 0.995
    train_freq: 1
    gradient_steps: 4               # = n_envs: one update per collected sample
    ent_coef: auto
train:
  total_timesteps: 300000           # ~45 min on 2 cores (SAC: ~110 steps/s, 4 updates per step)
  checkpoint_interval: 50000
  eval_interval: 25000
  eval_scenarios: null
  device: cpu
