class InvalidNamespaceException(Exception):
    """A ROS namespace that rcl would refuse."""
