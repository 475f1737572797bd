"""grasprepro: a reproducibility harness for GR-AttNet (Zhou et al., PLoS One 2025)."""

__version__ = "0.1.0"


class GraspReproError(Exception):
    """An error the harness reports to the user as one clear line (file, line or key named)."""


def json_object(text: str, option: str, expected: str = "a JSON object") -> dict:
    """A command's JSON option that must hold an object; anything else is an error naming `option`."""
    import json

    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        raise GraspReproError(f"{option}: not valid JSON ({error})") from None
    if not isinstance(value, dict):
        raise GraspReproError(f"{option}: expected {expected}, got {value!r}")
    return value
