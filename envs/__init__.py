"""Gymnasium environments of the swimming robots; importing this package registers them."""

from gymnasium.envs.registration import register

register(
    id="SnakePathFollowing-v0",
    entry_point="envs.snake.env:SnakePathFollowingEnv",
    max_episode_steps=None,
)

register(
    id="BatoidWaypoint-v0",
    entry_point="envs.batoid.env:BatoidWaypointEnv",
    max_episode_steps=None,
)
