experiment:
  name: snake_current_residual_ppo
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral
    action_mode: gait
    modulate_frequency: false
    phi0_max_deg: 30.0
    observation_fields:
    - cross_track_error
    - heading_error
    - path_velocity
    - previous_action
    - cross_track_integral
    cross_track_integral_band: 0.3
    max_episode_seconds: 120.0
    start_offset_range:
    - 0.5
    - 3.0
    start_heading_max_deg: 180.0
    random_current_max: 0.08
    random_current_min: 0.03
    progress_weight: 1.0
    cross_track_weight: 1.0
    out_of_band_weight: 5.0
    on_path_weight: 2.0
    energy_weight: 0.05
    corridor_penalty: 1000.0
  n_envs: 64
  vectorization: native
  normalize:
    observation: true
    reward: true
    clip_observation: 10.0
    clip_reward: 10.0
  residual: ilos
  residual_scale: 0.5
  residual_gains: baselines/tuned/current/ilos-tuned.json
algo:
  name: ppo
  net_arch:
  - 64
  - 64
  ppo:
    learning_rate: 0.0003
    n_steps: 128
    batch_size: 2048
    n_epochs: 10
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    log_std_init: -1.0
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
  mirror_symmetric: true
train:
  total_timesteps: 2000000
  checkpoint_interval: 500000
  eval_interval: 10000000
  eval_scenarios:
  - lateral-parallel-1.8
  eval_episodes: 1
  device: cpu
  torch_threads: 1
  log_interval: 1
  simulator_threads: null
