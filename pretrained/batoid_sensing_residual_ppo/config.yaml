experiment:
  name: batoid_sensing_residual_ppo
  seed: 0
env:
  id: BatoidWaypoint-v0
  kwargs:
    course: random
    action_mode: gait
    control_period: 0.25
    max_episode_seconds: 120.0
    start_offset_range:
    - 0.5
    - 1.5
    start_heading_max_deg: 60.0
    sensors: true
    actuator_errors: true
    energy_weight: 0.45
    cross_track_weight: 2.0
    corridor_penalty: 50.0
  eval_kwargs:
    estimate_margin_sigmas: 2.0
  train_kwargs:
    estimate_margin_sigmas_range:
    - 0.0
    - 3.0
  n_envs: 64
  vectorization: native
  normalize:
    observation: true
    reward: true
    clip_observation: 10.0
    clip_reward: 10.0
  residual: lqr
  residual_scale: 0.5
  residual_gains: null
algo:
  name: ppo
  net_arch:
  - 64
  - 64
  ppo:
    learning_rate: 0.0003
    n_steps: 256
    batch_size: 2048
    n_epochs: 10
    gamma: 0.995
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    log_std_init: 0.0
    use_sde: false
    sde_sample_freq: -1
  sac:
    learning_rate: 0.0003
    buffer_size: 200000
    learning_starts: 1000
    batch_size: 256
    tau: 0.005
    gamma: 0.99
    train_freq: 1
    gradient_steps: 1
    ent_coef: auto
  mirror_symmetric: false
train:
  total_timesteps: 3000000
  checkpoint_interval: 250000
  eval_interval: 250000
  eval_scenarios: null
  eval_episodes: 1
  device: cpu
  torch_threads: 1
  log_interval: 1
  simulator_threads: null
evolution: null
