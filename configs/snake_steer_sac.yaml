# Steering track (issue 11) with SAC: the same task, observation and reward as
# configs/snake_steer_ppo.yaml (PPO sets only phi_0 of the paper's lateral undulation, LOS's
# authority; read that file's header for the task and the targets), learned off-policy.
# STATUS: SAC does NOT learn the task within the 10-minute budget. Three tries on seed 0, each
# measured on 10 held-out randomized starts (120 s) beside paper LOS (10/10 converged):
#   gradient_steps 2, lr 3e-4, 300k steps (640 s, 477 steps/s): 0/10 converged, steady 3.4 m
#   gradient_steps 4, lr 1e-3, 200k steps (1164 s, 176 steps/s): 1/10 converged, steady 0.17 m,
#     1,165 J/m: phi_0 chatters (mean |change| of the normalized action 0.37 per step; PPO
#     0.017)  <- this file
#   the same + action_rate_weight 2 (1461 s): 0/10 converged, steady 1.8 m
# The wall times are on 2 cores shared with 3-4 other training jobs. What limits it is the
# number of updates: with 4 updates per 16 samples, ~45 updates/s on these cores, 10 minutes
# buy ~30k updates. PPO (snake_steer_ppo.yaml) converges in every episode after 2M samples in
# 166 s (idle machine). The batoid's SAC config is configs/batoid_sensing_sac.yaml.
experiment:
  name: snake_steer_sac
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral
    action_mode: gait
    modulate_frequency: false
    phi0_max_deg: 30.0
    observation_fields: [cross_track_error, heading_error, path_velocity, previous_action]
    max_episode_seconds: 60.0
    start_offset_range: [0.5, 3.0]
    start_heading_max_deg: 100.0
    cross_track_weight: 10.0
    out_of_band_weight: 2.0
    on_path_weight: 2.0
    energy_weight: 0.05
  n_envs: 16                        # one batched simulator
  vectorization: native
  normalize:
    observation: true
    reward: false                   # SAC's entropy tuning prefers the raw reward scale
algo:
  name: sac
  net_arch: [64, 64]                # as the PPO config: a quarter of SB3's [256, 256] per update
  sac:
    learning_rate: 1.0e-3
    buffer_size: 500000
    learning_starts: 10000
    batch_size: 256
    tau: 0.005
    gamma: 0.99                     # as PPO: 0.1 s steps, horizon ~10 s
    train_freq: 1
    gradient_steps: 4               # 4 updates per 16 samples: the updates are the cost
    ent_coef: auto
train:
  total_timesteps: 200000
  checkpoint_interval: 100000
  eval_interval: 10000000
  eval_scenarios: [lateral-parallel-1.8]
  device: cpu
