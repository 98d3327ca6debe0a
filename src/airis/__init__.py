"""airis: industrial robotics and intelligent systems toolkit.

Each paper of *Advances in Industrial Robotics and Intelligent Systems* becomes one
subsystem (``airis.placement``, ...) built on the shared core (``airis.core``).
"""

from airis.errors import AirisError, InfeasibleError, InputError, RobotModelError

__version__ = "0.1.0"

__all__ = ["AirisError", "InfeasibleError", "InputError", "RobotModelError", "__version__"]
