import os


def get_rmw_implementation_identifier():
    """The rmw ROS 2 would load: RMW_IMPLEMENTATION, else its default."""
    return os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
