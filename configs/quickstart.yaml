# The README's main job: a short PPO run (~3 minutes on 2 cores) on the snake's path following
# (lateral undulation, the agent steers with the joint offset phi_0), then `evaluate.py` puts
# it beside LOS. It learns to approach the path; matching LOS takes the longer snake_ppo.yaml.
experiment:
  name: quickstart
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral
    action_mode: gait
    max_episode_seconds: 40.0
    start_offset_range: [0.5, 2.0]
    start_heading_max_deg: 60.0
  n_envs: 16
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  ppo:
    n_steps: 128                    # 16 x 128 = 2048 samples per update
    batch_size: 512
    n_epochs: 10
    learning_rate: 1.0e-3           # short run: a larger step than snake_ppo.yaml
    gamma: 0.99
train:
  total_timesteps: 150000
  checkpoint_interval: 50000
  eval_interval: 50000
  eval_scenarios: [lateral-parallel-0.89, lateral-parallel-1.8, lateral-toward-1.9]
  device: cpu
