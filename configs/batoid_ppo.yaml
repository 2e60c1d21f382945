# PPO learns waypoint following for the soft batoid by gait modulation: per fin, the flapping
# amplitude and frequency (the commands the robot's flappers take), on random courses.
experiment:
  name: batoid_ppo
  seed: 0
env:
  id: BatoidWaypoint-v0
  kwargs:
    course: random                  # 2-4 legs of 3-10 m, turns up to 120 deg, drawn per episode
    action_mode: gait               # [A_L, f_L, A_R, f_R]: A in [0, 30] deg, f in [0.8, 2] Hz
    control_period: 0.25            # s per decision (several flapping cycles are ~1 s)
    max_episode_seconds: 120.0      # ~25 m at top speed: long courses are cut (truncated)
    start_offset_range: [0.5, 1.5]  # m, random side
    start_heading_max_deg: 60.0
    energy_weight: 0.01             # per J of flapper input energy (~1 W per fin at 30 deg)
  n_envs: 16                        # one batched simulator steps all 16 robots at once
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  ppo:
    n_steps: 256                    # 16 x 256 = 4096 samples (~8.5 episodes' worth) per update
    batch_size: 512
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.995                    # 0.25 s steps: horizon ~ 50 s, the drag time constant x 5
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
train:
  total_timesteps: 1000000          # ~70 simulated hours; ~2.5 min on 2 cores (~7,600 steps/s)
  checkpoint_interval: 100000
  eval_interval: 50000
  eval_scenarios: null              # line, square, zigzag from 1 m off, 45 deg (LQR beside)
  device: cpu
