"""frisbee-gym: reinforcement learning on a verified flying-disc simulator.

Importing the package registers the Gymnasium environments (Gymnasium 1.x loads no plugin entry
points, so registration has to happen on import) and does nothing else.

* ``FrisbeeThrow-v0``: choose the release (speed, spin, pitch, roll, angle of attack); one throw per episode.
* ``ArmThrow-v0``: drive the six-DOF throwing arm of Hummel (2003) Ch. 4 with muscle excitations until release.

The physics lives in :mod:`frisbee_gym.physics` and knows nothing of Gymnasium.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from frisbee_gym.envs import ARM_THROW_ID, FRISBEE_THROW_ID

__version__ = "0.1.0"


def _register() -> None:
    specs = [
        dict(
            id=FRISBEE_THROW_ID,
            entry_point="frisbee_gym.envs.frisbee_throw:FrisbeeThrowEnv",
            vector_entry_point="frisbee_gym.envs.vector:FrisbeeThrowVectorEnv",
        ),
        dict(
            id=ARM_THROW_ID,
            entry_point="frisbee_gym.envs.arm_throw:ArmThrowEnv",
            vector_entry_point="frisbee_gym.envs.arm_vector:ArmThrowVectorEnv",
        ),
    ]
    # ``gym.make("frisbee_gym:FrisbeeThrow-v0")`` imports this module, then looks the bare id up.
    for spec in specs:
        if spec["id"] not in registry:
            register(**spec)


_register()

__all__ = ["__version__"]
