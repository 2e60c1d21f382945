"""Mirror-symmetric PPO policies: the symmetry of the task built into the network.

A snake swimming to a path from its left is the mirror image of one swimming from its right:
reflect the state about the path and the dynamics, the rewards and the start and current
distributions are unchanged (``docs/envs.md#mirror-symmetry``). The optimal policy then
satisfies pi(M s) = A pi(s), with M and A the diagonal sign matrices of the observation and
the action in the mirror image (the env declares them: ``SnakeTaskConfig.mirror_signs``). An
unconstrained network need not learn that, and with one training seed in three it did not:
it converged on one side of the path only
(``docs/learning.md#mirror-symmetric-policies-and-the-corridor-exit``).

:class:`MirrorSymmetricPolicy` makes the symmetry exact by averaging the network over the
state and its image: the mean action is (f(s) + A f(M s)) / 2 and the value (V(s) + V(M s))
/ 2, so every update teaches both sides. With gSDE (``algo.ppo.use_sde``) the exploration
noise is made equivariant too (:class:`MirroredStateDependentNoise`).
:class:`MirroredRunningMeanStd` keeps VecNormalize's observation statistics symmetric (it
updates on every observation and its image), so that normalizing commutes with the mirror and
the symmetry holds on the raw observation too.
"""

from __future__ import annotations

import numpy as np
import torch as th
from stable_baselines3.common.distributions import (
    DiagGaussianDistribution,
    Distribution,
    StateDependentNoiseDistribution,
)
from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy
from stable_baselines3.common.running_mean_std import RunningMeanStd


class MirrorSymmetricPolicy(ActorCriticPolicy):
    """SB3's actor-critic MLP policy, made equivariant under the mirror image of the state:
    ``observation_signs`` and ``action_signs`` (+-1 per entry) are M and A above."""

    def __init__(
        self,
        *args,
        observation_signs: list[float],
        action_signs: list[float],
        **kwargs,
    ) -> None:
        super().__init__(*args, **kwargs)
        if not isinstance(
            self.action_dist, (DiagGaussianDistribution, StateDependentNoiseDistribution)
        ):
            raise ValueError("a mirror-symmetric policy needs a Gaussian policy")
        obs_dim = self.observation_space.shape[0]
        act_dim = self.action_space.shape[0]
        if len(observation_signs) != obs_dim or len(action_signs) != act_dim:
            raise ValueError(
                f"mirror signs for {len(observation_signs)} observations and "
                f"{len(action_signs)} actions, but the env has {obs_dim} and {act_dim}"
            )
        self.register_buffer("observation_signs", th.tensor(observation_signs, dtype=th.float32))
        self.register_buffer("action_signs", th.tensor(action_signs, dtype=th.float32))
        if isinstance(self.action_dist, StateDependentNoiseDistribution):
            noise = MirroredStateDependentNoise(self.action_signs, act_dim, **self.dist_kwargs)
            noise.latent_sde_dim = self.action_dist.latent_sde_dim
            noise.sample_weights(self.log_std)
            self.action_dist = noise

    def _with_image(self, obs: th.Tensor) -> th.Tensor:
        """The batch of observations followed by their mirror images."""
        obs = obs.float()
        return th.cat([obs, obs * self.observation_signs])

    def _actor(self, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """The mean action and the actor's last layer on the state and on its image."""
        features = BasePolicy.extract_features(
            self, self._with_image(obs), self.pi_features_extractor
        )
        latent = self.mlp_extractor.forward_actor(features)
        direct, image = self.action_net(latent).chunk(2)
        return 0.5 * (direct + image * self.action_signs), latent

    def _value(self, obs: th.Tensor) -> th.Tensor:
        features = BasePolicy.extract_features(
            self, self._with_image(obs), self.vf_features_extractor
        )
        direct, image = self.value_net(self.mlp_extractor.forward_critic(features)).chunk(2)
        return 0.5 * (direct + image)

    def _distribution(self, obs: th.Tensor) -> Distribution:
        mean, latent = self._actor(obs)
        if isinstance(self.action_dist, MirroredStateDependentNoise):
            return self.action_dist.proba_distribution(mean, self.log_std, latent)
        return self.action_dist.proba_distribution(mean, self.log_std)

    def forward(self, obs: th.Tensor, deterministic: bool = False):
        distribution = self._distribution(obs)
        actions = distribution.get_actions(deterministic=deterministic)
        log_prob = distribution.log_prob(actions)
        return actions.reshape((-1, *self.action_space.shape)), self._value(obs), log_prob

    def evaluate_actions(self, obs: th.Tensor, actions: th.Tensor):
        distribution = self._distribution(obs)
        return self._value(obs), distribution.log_prob(actions), distribution.entropy()

    def get_distribution(self, obs: th.Tensor) -> Distribution:
        return self._distribution(obs)

    def predict_values(self, obs: th.Tensor) -> th.Tensor:
        return self._value(obs)


class MirroredStateDependentNoise(StateDependentNoiseDistribution):
    """gSDE (Raffin et al. 2022, arXiv:2005.05719) whose noise is equivariant: for one draw of
    the exploration matrix, the noise in the mirrored state is the mirrored noise.

    gSDE's noise is the actor's last layer phi(s) times a random matrix. Here an action that
    keeps its sign in the mirror image gets the noise of the even part (phi(s) + phi(M s)) / 2,
    one that changes sign that of the odd part (phi(s) - phi(M s)) / 2; both stay linear in
    the matrix, so the action is Gaussian with the per-action variance below. ``latent_sde``
    is the actor's last layer on the batch followed by its images (``_with_image``)."""

    def __init__(self, action_signs: th.Tensor, action_dim: int, **kwargs) -> None:
        super().__init__(action_dim, **kwargs)
        self.keeps_sign = action_signs > 0

    def proba_distribution(self, mean_actions, log_std, latent_sde):
        self.keeps_sign = self.keeps_sign.to(mean_actions.device)
        if not self.learn_features:
            latent_sde = latent_sde.detach()
        direct, image = latent_sde.chunk(2)
        self._even, self._odd = 0.5 * (direct + image), 0.5 * (direct - image)
        self._latent_sde = self._even
        std_squared = self.get_std(log_std) ** 2
        variance = th.where(
            self.keeps_sign, th.mm(self._even**2, std_squared), th.mm(self._odd**2, std_squared)
        )
        self.distribution = th.distributions.Normal(mean_actions, th.sqrt(variance + self.epsilon))
        return self

    def sample(self) -> th.Tensor:
        noise = th.where(self.keeps_sign, self.get_noise(self._even), self.get_noise(self._odd))
        actions = self.distribution.mean + noise
        return actions if self.bijector is None else self.bijector.forward(actions)


class MirroredRunningMeanStd(RunningMeanStd):
    """Running mean and variance of observations and of their mirror images (``signs``): the
    mean of every sign-changing entry stays zero, so normalizing commutes with the mirror."""

    def __init__(self, signs: np.ndarray, epsilon: float = 1e-4) -> None:
        super().__init__(epsilon=epsilon, shape=np.shape(signs))
        self.signs = np.asarray(signs, dtype=float)

    def update(self, arr: np.ndarray) -> None:
        super().update(np.concatenate([arr, arr * self.signs]))
