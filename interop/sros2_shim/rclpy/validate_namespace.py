import re

from .exceptions import InvalidNamespaceException


def validate_namespace(name):
    """rcl's namespace rules in short: absolute, [A-Za-z0-9_/] only, no '//', no trailing '/'."""
    if (
        not name.startswith("/")
        or "//" in name
        or (len(name) > 1 and name.endswith("/"))
        or not re.fullmatch(r"[A-Za-z0-9_/]+", name)
    ):
        raise InvalidNamespaceException(f"invalid namespace: {name!r}")
    return True
