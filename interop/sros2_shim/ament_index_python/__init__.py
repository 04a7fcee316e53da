"""Where an installed sros2 keeps its share files: here, the checkout's sros2/ folder."""
import os


def get_package_share_directory(name):
    if name != "sros2":
        raise LookupError(name)
    return os.environ["SROS2_SHARE"]
