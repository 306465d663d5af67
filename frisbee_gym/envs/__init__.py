"""The Gymnasium environments: ``FrisbeeThrow-v0`` (:mod:`.frisbee_throw`, batched in :mod:`.vector`) and
``ArmThrow-v0`` (:mod:`.arm_throw`). They are registered by ``import frisbee_gym``; nothing here imports them.
"""
