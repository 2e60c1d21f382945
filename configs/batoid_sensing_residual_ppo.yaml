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
# mean over seeds [95 % t interval], x LQR's, trained by the code whose EKF Jacobian is the tangent
# through RK4 (docs/sensing.md#the-filters-jacobian-through-the-rk4-stages-ten-seeds-retrained-shipped),
# the policy evaluated with eval_kwargs' margin (k = 2), the LQR with the thesis's rule:
#   courses-sensing:    completed 600 of 600 (LQR 0.85)             target 1: met
#                       overshoot 0.42 [0.33, 0.50] x               <= 0.5: met
#                       energy 0.48 x                               <= 0.9: met
#                       time to finish 0.69 x                       <= 1: met
#   randomized-sensing: completed 199 of 200 (LQR 0.95): missed by one run; overshoot 0.48 [0.40,
#                       0.57] x: not resolved; energy 0.48 x: met; time 0.63 x: met
#   line, +-45 deg:     steady mean |e| 0.19 [0.17, 0.20] m (LQR 0.31 m)  < 0.1 m: missed
# With the ten seeds trained before the Jacobian changed (no difference significant but the
# line's), twenty seeds: 1,599 of 1,600 runs finish, overshoot 0.41x (named) and 0.45x [0.40, 0.495]
# (random), energy 0.48-0.49x, time 0.63-0.69x, line 0.18 m.
# Against the tuned LQR (baselines/tuned/sensing/lqr-tuned.json; ours, not the issue's), the ten
# seeds: overshoot 0.27x / 0.41x and energy 0.61x / 0.58x (named / random: met), time to
# finish 1.08x / 1.08x (missed: the tuned design swims faster by taking the corners wide).
# train_kwargs draws the margin's k per training episode from [0, 3], so that the policy sees the
# estimate's legs switch late; k = 2 was chosen from {2, 2.5, 3} on validation episodes (--seed 500)
# of seeds 0 and 1, before the held-out runs. Trained without late switches (by the thesis's rule)
# ten seeds finished 796 of 800 at the k their validation chose (1.5), overshooting 0.34x
# (named) and 0.42x (random) on 0.47-0.48x the energy: the late switches buy the last runs for
# 0.07 [0.01, 0.13] of the LQR's overshoot and 0.04 of its energy on the named courses.
# Training: 504-579 s alone on 2 cores (seed 0, pretrained/batoid_sensing_residual_ppo), 428-550 s per
# seed with two runs sharing the cores (the central-difference Jacobian before: 486-772 s).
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
  train_kwargs:                     # the training robots only (not evaluated on):
    estimate_margin_sigmas_range: [0.0, 3.0]  # the leg-switch margin's k drawn per episode, so
                                    # that training sees the legs switch late as well as on time
  eval_kwargs:                      # the trained policy's guidance at evaluation (not in training):
    estimate_margin_sigmas: 2.0     # its legs switch on the estimate 2 sigma of the EKF past the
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
  total_timesteps: 3000000          # 504-579 s alone on 2 cores (one thread each: 428-550 s two at once)
  checkpoint_interval: 250000
  eval_interval: 250000
  eval_scenarios: null
  device: cpu
