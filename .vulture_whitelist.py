"""Names vulture (the dead-code check of .ci/run) cannot see used: called by a framework, read by name, or
kept on purpose. Each line names its reason; a line whose name becomes really unused goes with it.

Vulture only parses this file (``_`` stands for any object); it is never imported.
"""

# Stable-Baselines3's policy and VecEnv API: SB3 calls these by name (predict's keyword, VecEnv methods,
# BaseCallback hooks).
episode_start  # predict(obs, state, episode_start, deterministic) in agents/arm.py, agents/baselines.py
_.set_attr  # VecEnv API (agents/sb3.py)
_.env_method  # VecEnv API (agents/sb3.py)
wrapper_class  # VecEnv.env_is_wrapped's argument (agents/sb3.py)
_._on_training_start  # BaseCallback hooks (agents/sb3.py)
_._on_step
_._on_training_end

# Gymnasium and RLlib
_.close_extras  # VectorEnv.close() calls it (frisbee_gym/envs/vector.py)
_.env_config  # RLlib's AlgorithmConfig field, set (benchmarks/bench_rllib.py)

# numpy and argparse attributes that are set, not read, by us
_.writeable  # ndarray.flags.writeable = False (frisbee_gym/envs/frisbee_throw.py)
_._negative_number_matcher  # argparse reads it: negative numbers as values (frisbee_gym/cli.py)

# Public API: fields and readouts for users, read through getattr / the docs, not by the package itself
CRr  # AeroModel's coefficient fields, read by name through coefficients() (frisbee_gym/physics/coefficients.py)
CMq
CRp
CNr
_.quaternion  # FlightResult readouts (frisbee_gym/physics/result.py)
_.landing_position  # FlightResult and BatchResult readouts
mtime_ns  # physics/jit.py _parse: an argument that only keys functools.cache's memo, so an edit is read again
_.predicted  # ImuFit's model log, for plots (frisbee_gym/identify/imufit.py)
_.remap  # SensorSpec's axis remap, written to and read from a log's header (frisbee_gym/identify/sensorlog.py)
fit_pivot_brake  # how ArmModel.pivot_brake was fitted (docs/arm.md), run by hand (frisbee_gym/arm/variants.py)
LWAXIS  # transcribed with the thesis's arm parameters; its use is cut off in the OCR (frisbee_gym/arm/params.py)

# pytest: module marks and fixtures requested by argument name
pytestmark  # tests/test_integrations.py
local_ray  # a fixture (tests/test_integrations.py)

# Public layouts for users (documented, read by nobody in the package)
OBS_NAMES  # frisbee_gym/envs/arm_throw.py: the observation layout
FAILURE_NAMES  # frisbee_gym/envs/arm_vector.py: the failure codes in words
