"""The one error hierarchy of terrainkit.

Every error a user can cause by what they give (a file, a parameter, a name) is a
:class:`TerrainkitError`; the CLI prints its message on one line and exits with 2.
"""

from __future__ import annotations

__all__ = [
    "EvaluatorError",
    "EvaluatorNotFound",
    "OutputError",
    "ParameterError",
    "RobotConfigError",
    "StudyConfigError",
    "TerrainFileError",
    "TerrainkitError",
]


class TerrainkitError(Exception):
    """Base class of every error terrainkit raises on bad input."""


class TerrainFileError(TerrainkitError):
    """A terrain file that cannot be read or breaks the terrain format.

    The message names the file, the feature (index and id, when there is one) and what is
    wrong: ``paper-3.geojson: feature 4 ("rock-2"): ring is not closed``.
    """

    def __init__(
        self,
        source: str,
        message: str,
        *,
        feature: int | None = None,
        feature_id: str | int | None = None,
        code: str | None = None,
    ) -> None:
        self.source = source
        self.feature = feature
        self.feature_id = feature_id
        self.code = code
        self.reason = message
        super().__init__(_locate(source, feature, feature_id) + message)

    def __reduce__(self):  # type: ignore[no-untyped-def]
        # Keyword-only arguments are not restored by the default pickling of exceptions, and
        # errors raised in worker processes must reach the CLI intact.
        keywords = {"feature": self.feature, "feature_id": self.feature_id, "code": self.code}
        return _rebuild_terrain_file_error, (self.source, self.reason, keywords)


class RobotConfigError(TerrainkitError):
    """A robot file or robot geometry that breaks a rule; the message names the key."""


class StudyConfigError(TerrainkitError):
    """A study file with an unknown key or a bad value."""


class ParameterError(TerrainkitError, ValueError):
    """A parameter outside its allowed range; the message names the parameter.

    ``parameter`` is the library's name of that parameter (``"distance"``, ``"m"``), when the
    error is about one, so that a command line can name its own flag for it instead.
    """

    def __init__(self, message: str, *, parameter: str | None = None) -> None:
        self.parameter = parameter
        super().__init__(message)

    def __reduce__(self):  # type: ignore[no-untyped-def]
        # As for TerrainFileError: the keyword must survive the trip back from a worker.
        return _rebuild_parameter_error, (str(self), self.parameter)


class OutputError(TerrainkitError):
    """An output that cannot be written where it was asked for (a folder, an input, no room)."""


class EvaluatorNotFound(TerrainkitError, LookupError):
    """An evaluator name that is not registered."""


class EvaluatorError(TerrainkitError):
    """An evaluator (a plugin) that cannot be called as hosts call it, or whose result is not a
    walk of the model; the message names the evaluator and what is wrong."""


def _rebuild_terrain_file_error(
    source: str, message: str, keywords: dict[str, object]
) -> TerrainFileError:
    return TerrainFileError(source, message, **keywords)  # type: ignore[arg-type]


def _rebuild_parameter_error(message: str, parameter: str | None) -> ParameterError:
    return ParameterError(message, parameter=parameter)


def _locate(source: str, feature: int | None, feature_id: str | int | None) -> str:
    where = f"{source}: "
    if feature is not None:
        where += f"feature {feature}"
        if feature_id is not None and feature_id != feature:
            where += f" ({_quote(feature_id)})"
        where += ": "
    return where


def _quote(value: str | int) -> str:
    return f'"{value}"' if isinstance(value, str) else str(value)
