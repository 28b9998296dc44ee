"""Gymnasium environments: ``wingslevel/ImageSurvey-v0`` and its native vector version.

Registered on ``import wingslevel``::

    import gymnasium as gym
    import wingslevel

    env = gym.make("wingslevel/ImageSurvey-v0", plan="rectangle", wind_mps=3.0)
    venv = gym.make_vec("wingslevel/ImageSurvey-v0", num_envs=1024,
                        vectorization_mode="vector_entry_point")
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from wingslevel.envs._options import FAILURE_NAMES, KIND_NAMES, OBS_NAMES
from wingslevel.envs.survey import ImageSurveyEnv
from wingslevel.envs.vector import ImageSurveyVectorEnv

__all__ = [
    "ENV_ID",
    "FAILURE_NAMES",
    "KIND_NAMES",
    "OBS_NAMES",
    "ImageSurveyEnv",
    "ImageSurveyVectorEnv",
]

#: Registered environment id.
ENV_ID = "wingslevel/ImageSurvey-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="wingslevel.envs.survey:ImageSurveyEnv",
        vector_entry_point="wingslevel.envs.vector:ImageSurveyVectorEnv",
    )
