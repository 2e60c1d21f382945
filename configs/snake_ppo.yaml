# PPO learns gait modulation for path following: it sets the joint offset phi_0 (steering) and
# the gait frequency omega of lateral undulation, the two quantities LOS and RAM's gait expose.
experiment:
  name: snake_ppo
  seed: 0
env:
  id: SnakePathFollowing-v0
  kwargs:
    gait: lateral
    action_mode: gait
    modulate_frequency: true        # omega in [60, 180] deg/s (reference gait: 120 deg/s)
    control_period: 0.1             # s per decision; LOS runs at the same rate
    max_episode_seconds: 60.0       # the paper's trials converge within 60 s
    start_offset_range: [0.0, 2.5]  # m, random side
    start_heading_max_deg: 100.0
    random_current_max: 0.03        # m/s: some robustness to currents without dominating
  n_envs: 16                        # one batched simulator steps all 16 robots at once
  vectorization: native
  normalize:
    observation: true               # observations are already O(1); running stats help PPO
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]                # small MLP: the task state is low-dimensional
  ppo:
    n_steps: 256                    # 16 x 256 = 4096 samples (~7 episodes' worth) per update
    batch_size: 512
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.995                    # 0.1 s steps: horizon ~ 20 s, the time scale of convergence
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
train:
  total_timesteps: 1000000          # ~1.5 h on 2 cores
  checkpoint_interval: 100000
  eval_interval: 50000
  eval_scenarios: null              # the six paper trials' start states, with this env's gait
  device: cpu
