"""The seven-segment throwing arm of Hummel (2003) Ch. 4 / App. C ``throw10.al``.

* :mod:`.params`: segment data (Table 4-2, App. C) and the stated choices where the text is silent.
* :mod:`.kinematics`: Table 4-3, the specified torso motion and the measured-throw reference profiles.
* :mod:`.derive`: the sympy Kane derivation that writes ``_generated_arm.py`` (numba, cached).
* :mod:`.model`: forward / inverse dynamics, the jitted integrator, the hand's state.
* :mod:`.newton_euler`: an independent numpy formulation, for verification.
* :mod:`.release`: the hand's state at release -> the flight core's initial state (compiled), and the
  disc pivoting out of the fingers.
* :mod:`.variants`: the switchable release geometry (:class:`~.variants.ArmModel`) and its calibration.
* :mod:`.control`: the computed-torque law that tracks the measured throw.
* :mod:`.actuators`: the joints' muscle torque generators (Hill torque/velocity, activation dynamics) and
  the torque box.
* :mod:`.step`: one env control step (and a batch of them) as one compiled call.

Importing this package imports nothing heavy; the submodules compile on first use.
"""
