# PPO learns a correction to the thesis's LQR for the batoid under sensing (issue 12;
# docs/sensing.md#a-residual-on-lqr). batoid_sensing_ppo.yaml's task, reward, network and PPO
# settings (sensors, EKF, actuator errors on; the policy and the LQR see the EKF's estimate),
# with the agent's action a correction added to LQR's on the same observation:
#   action = clip(LQR(observation) + 0.5 * agent(observation), -1, 1)   (agents/residual.py)
# An untrained agent swims as LQR on the estimate does, so learning starts from the thesis's loop.
# STATUS (3M steps; seeds 0-9, train.py --config batoid_sensing_residual_ppo --set experiment.seed=S;
# each evaluated with evaluate.py --run RUN --suite courses-sensing --episodes 20 --no-baseline (and
# randomized-sensing --episodes 2, line-headings-sensing --episodes 10), aggregated by
# python -m evaluation.seeds --targets configs/targets/batoid_sensing.yaml (the line:
# batoid_sensing_line.yaml) --reference <LQR's evaluate.py --controller lqr on the same suite>):
# mean over seeds [95 % t interval], x LQR's (docs/sensing.md#three-million-steps-ten-seeds-shipped),
# the policy evaluated with eval_kwargs' margin (k = 1.5), the LQR with the thesis's rule:
#   courses-sensing:    completed 598 of 600 (LQR 0.85)             target 1: missed
#                       overshoot 0.34 [0.31, 0.37] x               <= 0.5: met
#                       energy 0.47 x                               <= 0.9: met
#                       time to finish 0.69 x                       <= 1: met
#   randomized-sensing: completed 198 of 200 (LQR 0.95): missed; overshoot 0.42 [0.38, 0.47] x: met;
#                       energy 0.48 x: met; time 0.62 x: met
#   line, +-45 deg:     steady mean |e| 0.17 [0.16, 0.18] m (LQR 0.31 m)  < 0.1 m: missed
# Against the tuned LQR (baselines/tuned/sensing/lqr-tuned.json; ours, not the issue's), the same
# ten seeds: overshoot 0.23x / 0.36x and energy 0.60x / 0.58x (named / random: met), time to
# finish 1.07x / 1.06x (missed: the tuned design swims faster by taking the corners wide).
# k = 1.5 was chosen on validation episodes (--seed 500) for these weights: no k of 0, 1, 1.5, 2
# finished every validation run, 1.5 and 2 lost the same one, and the smaller was kept. With
# k = 2 (the 2M-step weights' choice, declared before the 3M-step results) all 800 held-out runs
# finish, overshoot 0.35 x and 0.44 x. Without a margin 779 of 800 finish (the leg switch on the
# estimate, docs/sensing.md#why-the-runs-fail-the-leg-switch-on-the-estimate). With 2M steps the
# ten seeds overshot 0.42 x (named) and 0.50 [0.45, 0.56] x (random, not resolved).
# Training: 536 s alone on 2 cores (seed 0, pretrained/batoid_sensing_residual_ppo: its policy
# weights are bit for bit the seed-0 run trained beside another), 526-556 s per seed with two
# runs sharing the cores (seeds 2-9).
# The energy saving is accelerate-and-coast with fin amplitudes switching 0-30 deg, which rests
# on the model's quasi-steady thrust (docs/sensing.md#a-residual-on-lqr).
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
    start_offset_range: [0.5, 1.5]
    start_heading_max_deg: 60.0
    sensors: true                   # GPS/IMU/encoder defaults of docs/sensing.md, EKF
    actuator_errors: true
    energy_weight: 0.45
    cross_track_weight: 2.0
    corridor_penalty: 50.0
  eval_kwargs:                      # the trained policy's guidance at evaluation (not in training):
    estimate_margin_sigmas: 1.5     # its legs switch on the estimate 1.5 sigma of the EKF past the
                                    # waypoint's normal line and inside its circle (docs/sensing.md)
  residual: lqr                     # the agent corrects LQR's action (on the estimate)
  residual_scale: 0.5               # a correction of up to half the action range
  n_envs: 64                        # robots per update (16: 1.8x the training time)
  vectorization: native
  normalize:
    observation: true
    reward: true
algo:
  name: ppo
  net_arch: [64, 64]
  ppo:
    n_steps: 256
    batch_size: 2048
    n_epochs: 10
    learning_rate: 3.0e-4
    gamma: 0.995
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
train:
  total_timesteps: 3000000          # 536 s alone on 2 cores (one thread each: 526-556 s two at once)
  checkpoint_interval: 250000
  eval_interval: 250000
  eval_scenarios: null
  device: cpu
