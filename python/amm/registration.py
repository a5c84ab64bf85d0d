"""Gymnasium IDs of amm.Env (docs/PYTHON.md, "Gymnasium IDs"): registered by ``import amm``.

``gym.make("amm/Road-v0")`` is ``amm.Env(layout="road")`` on the built-in quick scenario;
every keyword of amm.Env passes through, ``scenario=`` included (a file whose layouts
include the ID's layout; ``layout=`` picks another).
"""

IDS = {"amm/Circular-v0": "circular", "amm/Road-v0": "road", "amm/Rectangular-v0": "rectangular"}


def register_envs():
    """Registers the IDs with gymnasium (again is a no-op); False without gymnasium."""
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - gymnasium is optional
        return False
    for env_id, layout in IDS.items():
        if env_id not in gymnasium.registry:
            # No max_episode_steps: the env truncates itself at episode.steps, which
            # overrides can change, so a TimeLimit wrapper would disagree with it.
            gymnasium.register(id=env_id, entry_point="amm.env:Env", kwargs={"layout": layout})
    return True
