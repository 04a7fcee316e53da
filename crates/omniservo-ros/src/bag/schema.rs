//! The `ros2msg` schemas a recorded bag carries — each type's `.msg` text followed by its
//! dependencies, as rosbag2 writes them — and the QoS profiles it offers, in rosbag2's YAML.

const SEPARATOR: &str =
    "================================================================================";

const TIME: &str = "builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const HEADER: &str = "std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
const VECTOR3: &str = "geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
const TWIST: &str = "geometry_msgs/Twist\nVector3 linear\nVector3 angular\n";
const POINT: &str = "geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str =
    "geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const POSE: &str = "geometry_msgs/Pose\nPoint position\nQuaternion orientation\n";
const POSE_COV: &str = "geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n";
const TWIST_COV: &str = "geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n";

/// A type's definition: its own fields, then each dependency after a separator line.
fn definition(body: &str, deps: &[&str]) -> String {
    let mut out = body.to_string();
    for dep in deps {
        let (name, fields) = dep.split_once('\n').expect("name line");
        out.push_str(&format!("{SEPARATOR}\nMSG: {name}\n{fields}"));
    }
    out
}

/// (type name, ros2msg definition) of a message type a recorder writes.
pub fn of(type_name: &str) -> Option<String> {
    Some(match type_name {
        "sensor_msgs/msg/Image" => definition(
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n\
             uint8 is_bigendian\nuint32 step\nuint8[] data\n",
            &[HEADER, TIME],
        ),
        "sensor_msgs/msg/CompressedImage" => definition(
            "std_msgs/Header header\nstring format\nuint8[] data\n",
            &[HEADER, TIME],
        ),
        "geometry_msgs/msg/Twist" => definition("Vector3 linear\nVector3 angular\n", &[VECTOR3]),
        "std_msgs/msg/String" => "string data\n".to_string(),
        "nav_msgs/msg/Odometry" => definition(
            "std_msgs/Header header\nstring child_frame_id\n\
             geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
            &[
                HEADER, TIME, POSE_COV, POSE, POINT, QUATERNION, TWIST_COV, TWIST, VECTOR3,
            ],
        ),
        _ => return None,
    })
}

/// A QoS profile as rosbag2 writes `offered_qos_profiles` (history 1 = keep last;
/// reliability 1 = reliable, 2 = best effort; durability 2 = volatile; durations unset).
pub fn qos_yaml(reliable: bool, depth: u32) -> String {
    let unset = "\n    sec: 0\n    nsec: 0";
    format!(
        "- history: 1\n  depth: {depth}\n  reliability: {}\n  durability: 2\n  \
         deadline:{unset}\n  lifespan:{unset}\n  liveliness: 1\n  \
         liveliness_lease_duration:{unset}\n  avoid_ros_namespace_conventions: false",
        if reliable { 1 } else { 2 }
    )
}
