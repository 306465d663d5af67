"""The Gymnasium environments: ``FrisbeeThrow-v0`` (:mod:`.frisbee_throw`, batched in :mod:`.vector`) and
``ArmThrow-v0`` (:mod:`.arm_throw`). They are registered by ``import frisbee_gym``; nothing here imports them.

The env ids have their home here; everything else that names an env (the registration, the tuned
hyperparameters, ``train.py``, ``agents/``) refers to these constants.
"""

FRISBEE_THROW_ID = "FrisbeeThrow-v0"
ARM_THROW_ID = "ArmThrow-v0"
ENV_IDS = (FRISBEE_THROW_ID, ARM_THROW_ID)

__all__ = ["ARM_THROW_ID", "ENV_IDS", "FRISBEE_THROW_ID"]
