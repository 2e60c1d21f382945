# Smoke run: finishes in well under two minutes on 2 cores and logs every metric family
# (task/, eval/, baseline/). Not meant to learn much.
experiment:
  name: smoke
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral
    max_episode_seconds: 10.0     # short episodes so that task/ metrics appear quickly
  n_envs: 8
  vectorization: native
  normalize:
    observation: true
    reward: false
algo:
  name: ppo
  net_arch: [32, 32]
  ppo:
    n_steps: 128                  # 8 envs x 128 = 1024 samples per update
    batch_size: 256
    n_epochs: 4
    learning_rate: 3.0e-4
train:
  total_timesteps: 4096
  checkpoint_interval: 2048
  eval_interval: 2048
  eval_scenarios: [lateral-parallel-0.89, lateral-toward-1.9]
  device: cpu
