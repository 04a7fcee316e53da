"""The rclpy names SROS2's keystore code imports (interop/sros2_shim/README.md)."""
