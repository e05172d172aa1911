"""The exceptions of fikm_ros: one base class, one subclass per kind of bad input."""


class FikmError(Exception):
    """Base class of every error fikm_ros raises on purpose; its message is meant for the user."""


class RobotFileError(FikmError):
    """A robot description (DH YAML or URDF) is missing, malformed or inconsistent."""


class ConfigError(FikmError):
    """A parameter, scenario or rule-base file has a bad value; the message names it."""


def require_positive(options: object, names: tuple[str, ...], prefix: str = '') -> None:
    """Raise ConfigError naming the first of the attributes names of options not > 0."""
    for name in names:
        value = getattr(options, name)
        if not value > 0:
            raise ConfigError(f'{prefix}{name} = {value!r} must be > 0')


class InputError(FikmError):
    """A runtime input (target, joint state) is rejected: NaN, wrong frame, missing joint."""


class NotConverged(FikmError):
    """A one-shot solve did not reach its tolerance; carries the best result found."""

    def __init__(self, message: str, result: object) -> None:
        """Keep the failing result so the caller can still report it."""
        super().__init__(message)
        self.result = result
