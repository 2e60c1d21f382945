experiment:
  name: snake_wave_es_integral
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral
    action_mode: gait
    phi0_max_deg: 30.0
    modulate_frequency: true
    omega_range_deg_s:
    - 60.0
    - 180.0
    modulate_amplitude: true
    modulate_wave: true
    alpha_range_deg:
    - 15.0
    - 45.0
    commanded_speed_range:
    - 0.04
    - 0.16
    max_episode_seconds: 60.0
    start_offset_range:
    - 0.5
    - 3.0
    start_heading_max_deg: 100.0
    progress_weight: 0.0
    speed_weight: 200.0
    cross_track_weight: 10.0
    energy_weight: 0.6
    gait_time_constant: 1.0
    out_of_band_weight: 2.0
    on_path_weight: 2.0
    observation_fields:
    - cross_track_error
    - heading_error
    - path_velocity
    - previous_action
    - commanded_speed
    - filtered_path_speed
    - speed_error_integral
  eval_kwargs: {}
  n_envs: 64
  vectorization: native
  normalize:
    observation: true
    reward: true
    clip_observation: 10.0
    clip_reward: 10.0
  residual: null
  residual_scale: 0.5
  residual_gains: null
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
  checkpoint_interval: 100000
  eval_interval: 1000000
  eval_scenarios:
  - lateral-parallel-1.8
  eval_episodes: 1
  device: cpu
  torch_threads: 1
  log_interval: 1
  simulator_threads: null
evolution:
  generations: 40
  population: 32
  episodes: 8
  sigma: 0.01
  learning_rate: 0.003
  layers: readout
  fitness: mean_return
  env:
    start_offset_range:
    - 0.0
    - 0.1
    start_heading_max_deg: 10.0
    energy_reference_speed: 0.1
