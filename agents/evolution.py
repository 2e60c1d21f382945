"""Evolution strategies on a trained policy's read-out: whole episodes, exploration held.

PPO explores with fresh Gaussian noise on every action, so the gradient it follows for a gait's
shape comes from deviations that last one control period. Cheaper travelling waves need a
coordinated move held for a whole stroke and more (docs/tasks.md#learned-wave-shapes).
Evolution strategies (Salimans et al. 2017, arXiv:1703.03864) explore in parameter space: each
candidate is the policy with its weights perturbed once, swum for whole episodes, and the
update follows the episode returns.

Here the perturbed weights are the actor's last layer (``action_net``: the read-out of the
features PPO learned), or with ``layers: actor`` every layer of the actor; the observation
normalization and the env's reward are the run's, unchanged. Per generation: ``population``
candidates in antithetic pairs (theta +- sigma eps), each swum deterministically on the same
``episodes`` start seeds (common random numbers), their mean returns ranked (centred ranks;
or, with ``fitness: episode_ranks``, ranked within each episode and the ranks averaged), and
theta moved by Adam along the estimated gradient. The unperturbed theta is swum beside them,
so the log shows the policy's own return on those episodes. Every robot of a generation runs
in one native batched env. On a residual run (``env.residual``) the actor's actions are
corrections to the base controller's, as in training (agents/residual.py).

    python -m agents.evolution --run RUN --out NEW_RUN [--generations 40] [--population 32]
        [--episodes 12] [--sigma 0.02] [--learning-rate 0.005] [--layers readout]
        [--fitness mean_return] [--seed 0] [--env KEY=VALUE ...]

``--env`` changes an argument of the search's episodes only (e.g. ``max_episode_seconds=120``;
the value is parsed as YAML). ``NEW_RUN`` is a run folder (the base's ``config.yaml``, and
``final/`` with the new weights and the base's normalizer), so ``evaluate.py --run NEW_RUN``
evaluates it; ``evolution.json`` holds the arguments and one line per generation. A training
config's ``evolution`` section runs the same search right after PPO, in the run folder itself
(agents/training.py).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import pydantic
import torch as th

from agents.checkpoints import NORMALIZER_FILE, run_model_folder, write_model_folder
from agents.config import ConfigError, EnvConfig, EvolutionConfig, load_config, parse_override
from agents.registry import ENV_SPECS
from agents.residual import residual_action
from agents.run_folder import RunFolderError, resolve_run_dir
from agents.symmetric import MirrorSymmetricPolicy
from agents.training import load_checkpoint

EVOLUTION_FILE = "evolution.json"
COPIED_FILES = ("config.yaml", "git.txt")  # the base run's files the new run folder keeps


class EvolutionError(Exception):
    """Bad input to the search (a one-line message for the command line)."""


class SearchedActor:
    """A PPO actor whose searched layers are given per robot: deterministic actions for a
    batch of robots, robot r with the searched weights ``theta[r]`` (each layer's weights,
    then its biases, flattened, layer after layer).

    ``layers``: ``"readout"`` searches the last layer (``action_net``) on the features of the
    frozen hidden layers; ``"actor"`` searches every layer of the actor (its hidden layers
    and the read-out), so that the features can change too."""

    def __init__(self, policy, layers: str = "readout") -> None:
        self.policy = policy
        self.whole = layers == "actor"
        hidden = list(policy.mlp_extractor.policy_net) if self.whole else []
        self.layers = [m for m in hidden if isinstance(m, th.nn.Linear)] + [policy.action_net]
        self.mirror = policy.action_signs if isinstance(policy, MirrorSymmetricPolicy) else None

    def parameters(self) -> np.ndarray:
        return np.concatenate(
            [
                part.detach().numpy().ravel()
                for layer in self.layers
                for part in (layer.weight, layer.bias)
            ]
        ).astype(np.float64)

    def set_parameters(self, theta: np.ndarray) -> None:
        with th.no_grad():
            for layer, (weight, bias) in zip(
                self.layers, self.robot_layers(theta[None]), strict=True
            ):
                layer.weight.copy_(weight[0])
                layer.bias.copy_(bias[0])

    def robot_layers(self, theta: np.ndarray) -> list[tuple[th.Tensor, th.Tensor]]:
        """Per-robot weights (B, out, in) and biases (B, out) of each searched layer, from
        searched weights ``theta`` (B, n); made once per episode rather than at every step."""
        theta = th.as_tensor(theta, dtype=th.float32)
        parts, start = [], 0
        for layer in self.layers:
            n_out, n_in = layer.weight.shape
            weight = theta[:, start : start + n_out * n_in].reshape(-1, n_out, n_in)
            start += n_out * n_in
            parts.append((weight, theta[:, start : start + n_out]))
            start += n_out
        return parts

    def _mean(self, obs: th.Tensor, layers: list[tuple[th.Tensor, th.Tensor]]) -> th.Tensor:
        """The action means of a batch of observations, robot r with ``layers``' row r."""
        x = self.policy.extract_features(obs, self.policy.pi_features_extractor)
        if not self.whole:
            x = self.policy.mlp_extractor.forward_actor(x)
        searched = iter(layers)
        for module in self.policy.mlp_extractor.policy_net if self.whole else ():
            if isinstance(module, th.nn.Linear):
                weight, bias = next(searched)
                x = th.einsum("bij,bj->bi", weight, x) + bias
            else:  # the activation
                x = module(x)
        weight, bias = next(searched)
        return th.einsum("bij,bj->bi", weight, x) + bias

    def act(self, obs: np.ndarray, layers: list[tuple[th.Tensor, th.Tensor]]) -> np.ndarray:
        """Actions (B, actions) for normalized observations (B, obs), robot r with row r of
        ``layers`` (:meth:`robot_layers`)."""
        with th.no_grad():
            obs_t = th.as_tensor(obs, dtype=th.float32)
            if self.mirror is None:
                mean = self._mean(obs_t, layers)
            else:  # MirrorSymmetricPolicy: (f(s) + A f(M s)) / 2
                image = self.policy._with_image(obs_t)[len(obs_t) :]
                mean = 0.5 * (self._mean(obs_t, layers) + self._mean(image, layers) * self.mirror)
        return mean.numpy().clip(-1.0, 1.0)


def episode_returns(
    task, normalize, actor: SearchedActor, theta, seeds, residual=None
) -> tuple[np.ndarray, int]:
    """The undiscounted return of each robot's episode, robot r swimming with the searched
    weights ``theta[r]`` from start seed ``seeds[r]`` (``normalize``: raw to policy observations;
    rewards after its episode ends are dropped), and the env steps of all the episodes.
    ``residual``: (base controller, scale) of a residual policy, whose actions are then the
    actor's corrections to the base's on the raw observations (agents/residual.py)."""
    obs = task.reset(np.arange(len(seeds)), list(seeds))
    returns = np.zeros(len(seeds))
    running = np.ones(len(seeds), dtype=bool)
    layers = actor.robot_layers(theta)
    base, scale = residual if residual is not None else (None, 0.0)
    if base is not None:
        base.reset()
    steps = 0
    while running.any():
        actions = actor.act(normalize(obs), layers)
        if base is not None:
            actions = residual_action(base.act(obs), actions, scale).astype(np.float32)
        obs, rewards, terminated, truncated, _ = task.step(actions)
        returns += np.where(running, rewards, 0.0)
        steps += int(running.sum())
        running &= ~(terminated | truncated)
    return returns, steps


def centred_ranks(values: np.ndarray) -> np.ndarray:
    """Fitness shaping: ranks scaled to [-0.5, 0.5] (robust to the returns' scale)."""
    ranks = np.empty(len(values))
    ranks[np.argsort(values)] = np.arange(len(values))
    return ranks / (len(values) - 1) - 0.5


def episode_ranks(returns: np.ndarray) -> np.ndarray:
    """The candidates' fitness as their centred rank within each episode, averaged over the
    episodes (``returns``: candidates x episodes): an episode whose returns spread widely (a
    fast commanded speed, where a per cent of speed error or a watt costs the most) then
    counts as much as one whose returns spread little."""
    return np.mean([centred_ranks(column) for column in returns.T], axis=0)


def antithetic_gradient(noise: np.ndarray, returns: np.ndarray, sigma: float) -> np.ndarray:
    """The ES estimate of the return's gradient at theta: ``noise`` (pairs, n) the directions,
    ``returns`` (2 pairs,) of theta + sigma eps for every pair, then of theta - sigma eps, both
    shaped together by :func:`centred_ranks`."""
    pairs = len(noise)
    shaped = centred_ranks(returns)
    return (shaped[:pairs] - shaped[pairs:]) @ noise / (2 * pairs * sigma)


class Adam:
    """Adam (Kingma and Ba 2015) ascending a gradient estimate."""

    def __init__(self, size: int, learning_rate: float, beta1=0.9, beta2=0.999, eps=1e-8):
        self.lr, self.beta1, self.beta2, self.eps = learning_rate, beta1, beta2, eps
        self.m, self.v, self.t = np.zeros(size), np.zeros(size), 0

    def step(self, gradient: np.ndarray) -> np.ndarray:
        self.t += 1
        self.m = self.beta1 * self.m + (1 - self.beta1) * gradient
        self.v = self.beta2 * self.v + (1 - self.beta2) * gradient**2
        m_hat = self.m / (1 - self.beta1**self.t)
        v_hat = self.v / (1 - self.beta2**self.t)
        return self.lr * m_hat / (np.sqrt(v_hat) + self.eps)


def _load_base(run: Path):
    """The config, the model folder and the resolved path of a PPO run folder (one-line errors)."""
    try:
        run = resolve_run_dir(run)
        config = load_config(run / "config.yaml")
    except (RunFolderError, ConfigError, OSError) as exc:
        raise EvolutionError(f"{run}: not a run folder ({exc})") from None
    if config.algo.name != "ppo":
        raise EvolutionError(f"{run}: evolution strategies take a PPO run, not {config.algo.name}")
    folder = run_model_folder(run)
    if folder is None or not (folder / NORMALIZER_FILE).is_file():
        raise EvolutionError(f"{run}: no complete model with observation statistics")
    return config, folder, run


def search_readout(
    model, env: EnvConfig, settings: EvolutionConfig, seed: int, stop=None, report=None
) -> list[dict]:
    """Evolve the read-out (or, with ``settings.layers`` "actor", every actor layer) of
    ``model`` (a PPO model, with its VecNormalize if it has one) in place, on episodes of
    ``env`` with ``settings.env`` over its arguments; one history row per generation, each
    passed to ``report(row, generations)`` (default: printed). A requested ``stop``
    (agents.stopping.StopRequest) ends the search after the running generation, the model
    then holding the weights reached so far."""
    pairs, episodes = settings.population // 2, settings.episodes
    robots = (settings.population + 1) * episodes
    search_kwargs = env.kwargs_with(settings.env)
    venv = ENV_SPECS[env.id].native_vec_env(robots, **search_kwargs)
    spec = env.residual_base()  # a residual run: the candidates are corrections to its base
    residual = None if spec is None else (spec.base_for(env.id, search_kwargs), spec.scale)
    normalizer = model.get_vec_normalize_env()
    normalize = normalizer.normalize_obs if normalizer is not None else np.asarray
    actor = SearchedActor(model.policy, settings.layers)
    theta = actor.parameters()
    adam = Adam(theta.size, settings.learning_rate)
    rng = np.random.default_rng(seed)
    history = []
    for generation in range(settings.generations):
        if stop is not None and stop.requested:
            break
        started = time.perf_counter()
        noise = rng.standard_normal((pairs, theta.size))
        candidates = np.concatenate(
            [theta[None], theta + settings.sigma * noise, theta - settings.sigma * noise]
        )
        seeds = rng.integers(0, 2**31 - 1, size=episodes)
        returns, steps = episode_returns(
            venv.task,
            normalize,
            actor,
            np.repeat(candidates, episodes, axis=0),
            np.tile(seeds, settings.population + 1),
            residual,
        )
        returns = returns.reshape(settings.population + 1, episodes)
        means = returns.mean(axis=1)
        by_rank = settings.fitness == "episode_ranks"
        fitness = episode_ranks(returns[1:]) if by_rank else means[1:]
        theta = theta + adam.step(antithetic_gradient(noise, fitness, settings.sigma))
        row = {
            "generation": generation,
            "return_of_theta": float(means[0]),
            "return_of_candidates": float(means[1:].mean()),
            "best_candidate": float(means[1:].max()),
            "env_steps": steps,
            "seconds": round(time.perf_counter() - started, 1),
        }
        history.append(row)
        (report or print_generation)(row, settings.generations)
    actor.set_parameters(theta)
    venv.close()
    return history


def print_generation(row: dict, generations: int) -> None:
    """One line of progress per generation."""
    print(
        f"generation {row['generation'] + 1}/{generations}: return {row['return_of_theta']:.1f}"
        f" (candidates {row['return_of_candidates']:.1f}, best {row['best_candidate']:.1f}),"
        f" {row['seconds']} s",
        flush=True,
    )


def write_history(
    path: Path, base_run: Path | None, settings: EvolutionConfig, seed: int, history: list[dict]
) -> dict:
    """``evolution.json``: where the search started, its settings and seed, its history."""
    result = {
        "base_run": None if base_run is None else str(base_run),
        "settings": {**settings.model_dump(mode="json"), "seed": seed},
        "history": history,
    }
    path.write_text(json.dumps(result, indent=2) + "\n")
    return result


def evolve(run: Path, out: Path, settings: EvolutionConfig, seed: int = 0, report=None) -> dict:
    """Evolve ``run``'s actor (``settings.layers``); write the new run folder ``out``; return
    evolution.json's contents."""
    config, folder, run = _load_base(run)
    try:
        config.env.kwargs_with(settings.env)
    except ValueError as exc:
        raise EvolutionError(f"--env: {exc}") from None
    if out.exists() and any(out.iterdir()):
        raise EvolutionError(f"{out}: the output folder exists and is not empty")
    th.set_num_threads(config.train.torch_threads)  # as in training: the same arithmetic
    venv = ENV_SPECS[config.env.id].native_vec_env(1, **config.env.kwargs)
    model = load_checkpoint(config, folder, venv)  # with the run's VecNormalize statistics
    history = search_readout(model, config.env, settings, seed, report=report)
    out.mkdir(parents=True, exist_ok=True)
    for name in COPIED_FILES:
        if (run / name).is_file():
            shutil.copy2(run / name, out / name)
    write_model_folder(model, out / "final")
    venv.close()
    return write_history(out / EVOLUTION_FILE, run, settings, seed, history)


def main(argv: list[str] | None = None) -> int:
    defaults = EvolutionConfig()
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--run", type=Path, required=True, help="the PPO run folder to start from")
    parser.add_argument("--out", type=Path, required=True, help="the new run folder")
    fields = [name for name in EvolutionConfig.model_fields if name != "env"]
    for name in fields:
        value = getattr(defaults, name)
        help_text = EvolutionConfig.model_fields[name].description
        parser.add_argument(
            f"--{name.replace('_', '-')}", type=type(value), default=value, help=help_text
        )
    parser.add_argument("--seed", type=int, default=0, help="the search's random seed")
    parser.add_argument(
        "--env",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an env argument for the search's episodes (repeatable)",
    )
    args = parser.parse_args(argv)
    try:
        env = dict(parse_override(item, "--env") for item in args.env)
        settings = EvolutionConfig(**{name: getattr(args, name) for name in fields}, env=env)
        evolve(args.run, args.out, settings, args.seed)
    except pydantic.ValidationError as exc:
        error = exc.errors()[0]
        option = "--" + str(error["loc"][0]).replace("_", "-")
        print(f"evolution: {option}: {error['msg'].removeprefix('Value error, ')}", file=sys.stderr)
        return 2
    except (ConfigError, EvolutionError) as exc:
        print(f"evolution: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
