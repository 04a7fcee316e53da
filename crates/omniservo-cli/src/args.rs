use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Visual servoing of a wheeled robot from omnidirectional bearings via the 1D trifocal tensor.
#[derive(Debug, Parser)]
#[command(name = "omniservo", version, about, allow_negative_numbers = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate the closed loop. Without --start: the paper's Table 1 study.
    Simulate(Box<SimulateArgs>),
    /// Write DIR/report.html (self-contained) from a folder written by `simulate --out DIR`.
    Report(ReportArgs),
    /// Estimate the 1D trifocal tensor from a CSV of bearing or pixel triplets.
    Estimate(EstimateArgs),
    /// Many closed-loop runs over starts and seeds, in parallel; CSV streamed with --out DIR.
    Sweep(Box<SweepArgs>),
    /// Every law over the same scenarios (TOML): compare.json, a table per scenario, "which
    /// law, when", the paper's claims weighed, figures and report.html (docs/peers.md).
    Compare(CompareArgs),
    /// Render omnidirectional PNG frames of the textured room at poses or along a trajectory.
    Render(RenderArgs),
    /// Track features through a folder of images and estimate the tensor per frame (§5.2).
    Track(TrackArgs),
    /// What a calibration file says (OpenCV cv::omnidir YAML or XML, Kalibr camchain, Basalt
    /// JSON, our TOML): model, parameters, image, field of view; pixels to rays and back.
    Camera(CameraArgs),
    /// The projection centre of a catadioptric camera from its images: the centre of the
    /// mirror's rim, with its uncertainty.
    Centre(CentreArgs),
    /// Teach a route in the simulator: an operator drives along waypoints, key images and
    /// each leg's features go to ROUTE/ (docs/teach-repeat.md).
    Teach(Box<TeachArgs>),
    /// Repeat a taught route in the simulator through its key images, forwards or backwards,
    /// and home on its last one.
    Repeat(Box<RepeatArgs>),
    /// A route's summary (key images, length, turns, legs), and its plan with --plot.
    Route(RouteArgs),
    /// The servo node on ROS 2: images in, geometry_msgs/Twist out (feature `ros2`).
    #[cfg(feature = "ros2")]
    Ros(Box<RosArgs>),
    /// A simulated robot on ROS 2: Twist in, rendered images and odometry out (feature `ros2`).
    #[cfg(feature = "ros2")]
    RosSim(Box<RosSimArgs>),
    /// Feed a ROS 2 bag (MCAP or .db3) through the servo node in the bag's time: what it would
    /// have commanded, image by image (feature `ros2`).
    #[cfg(feature = "ros2")]
    Replay(Box<ReplayArgs>),
    /// SROS2 keystores without a ROS installation: a CA and the domain's governance, then an
    /// enclave per node with exactly its topics (feature `ros2`; docs/ros2.md).
    #[cfg(feature = "ros2")]
    Keystore(KeystoreArgs),
}

#[cfg(feature = "ros2")]
#[derive(Debug, Args)]
pub struct KeystoreArgs {
    #[command(subcommand)]
    pub action: KeystoreAction,
}

#[cfg(feature = "ros2")]
#[derive(Debug, Subcommand)]
pub enum KeystoreAction {
    /// A new keystore in DIR (as `ros2 security create_keystore`): public/, private/,
    /// enclaves/governance.xml and .p7s.
    Create {
        dir: PathBuf,
        /// The ROS domain the governance covers (default: ROS_DOMAIN_ID, else 0).
        #[arg(long)]
        domain: Option<u16>,
    },
    /// An enclave NAME in the keystore DIR (as `ros2 security create_enclave`): an identity
    /// and its permissions. /omniservo/servo and /omniservo/robot are granted their node's
    /// default topics; any other name exactly the topics given.
    Enclave {
        dir: PathBuf,
        name: String,
        /// The ROS domain the permissions cover (default: ROS_DOMAIN_ID, else 0).
        #[arg(long)]
        domain: Option<u16>,
        /// A topic the enclave may publish (repeatable; replaces the built-in grants; `*`:
        /// every topic).
        #[arg(long, value_name = "TOPIC")]
        publish: Vec<String>,
        /// A topic the enclave may subscribe to (repeatable; replaces the built-in grants).
        #[arg(long, value_name = "TOPIC")]
        subscribe: Vec<String>,
        /// A node (fully qualified, e.g. /omniservo/omniservo) whose parameter services the
        /// enclave runs (repeatable; replaces the built-in grants).
        #[arg(long, value_name = "NODE")]
        node: Vec<String>,
    },
}

/// Where a ROS 2 node joins the graph.
#[cfg(feature = "ros2")]
#[derive(Debug, Args)]
pub struct RosNetworkArgs {
    /// ROS_DOMAIN_ID (default: the environment's, else 0).
    #[arg(long)]
    pub domain: Option<u16>,
    /// Only the loopback interface (127.0.0.1): both nodes on this machine.
    #[arg(long)]
    pub localhost: bool,
    /// SROS2 keystore (as ROS_SECURITY_KEYSTORE, which it overrides): join with DDS Security,
    /// enforced unless ROS_SECURITY_STRATEGY=Permissive (docs/ros2.md, "Securing the robot").
    #[arg(long, value_name = "DIR")]
    pub keystore: Option<PathBuf>,
    /// SROS2 enclave in the keystore (default /omniservo/servo for `ros`, /omniservo/robot
    /// for `ros-sim`); ROS_SECURITY_ENCLAVE_OVERRIDE overrides it, as in ROS 2.
    #[arg(long, value_name = "NAME")]
    pub enclave: Option<String>,
    /// TOML file: its [robot] table (law, estimator, msac, limits, premotion, failsafe,
    /// camera, frontend; docs/configuration.md) sets the servo node, the whole file (with
    /// [sim]) the simulated robot of `ros-sim`; flags override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Camera preset (with --config, the file's camera unless given).
    #[arg(long)]
    pub camera: Option<CameraArg>,
    /// The camera from a calibration file (see `omniservo camera`), over --config's.
    #[arg(long, value_name = "FILE", conflicts_with = "camera")]
    pub calibration: Option<PathBuf>,
    /// Topic of the camera images (sensor_msgs/Image).
    #[arg(long, default_value = "/camera/image_raw")]
    pub image_topic: String,
    /// Topic of the velocity commands (geometry_msgs/Twist).
    #[arg(long, default_value = "/cmd_vel")]
    pub cmd_vel_topic: String,
    /// Topic of the odometry (nav_msgs/Odometry).
    #[arg(long, default_value = "/odom")]
    pub odom_topic: String,
}

#[cfg(feature = "ros2")]
#[derive(Debug, Args)]
pub struct RosArgs {
    #[command(flatten)]
    pub net: RosNetworkArgs,
    /// Target image (PNG, JPEG or PGM). Without it, send "teach" on the command topic and
    /// the next image becomes the target.
    #[arg(long, value_name = "FILE")]
    pub target: Option<PathBuf>,
    #[command(flatten)]
    pub servo: ServoArgs,
    /// Topic of the node's JSON status (std_msgs/String).
    #[arg(long, default_value = "/omniservo/status")]
    pub status_topic: String,
    /// Topic of commands (std_msgs/String: "teach", "stop").
    #[arg(long, default_value = "/omniservo/command")]
    pub command_topic: String,
    /// Log odometry in the report (never used for control).
    #[arg(long)]
    pub log_odom: bool,
    /// Leave once done or stopped, printing the report as JSON.
    #[arg(long)]
    pub exit_when_finished: bool,
    /// Record what the node receives and sends (images, commands, status, odometry, the
    /// target) to this MCAP bag; `omniservo replay` plays it back.
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// Record every N-th image only (a decimated bag no longer replays to the same commands).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub record_images_every: usize,
    /// Repeat this taught route (`omniservo teach --out`, docs/teach-repeat.md) instead of
    /// homing on a target; the robot starts on the route's first key image.
    #[arg(long, value_name = "DIR", conflicts_with = "target")]
    pub route: Option<PathBuf>,
    /// With --route: drive it from its end back to its start.
    #[arg(long, requires = "route")]
    pub reverse: bool,
    /// With --route: the robot is anywhere near the route; find where from the first image.
    #[arg(long, requires = "route")]
    pub join: bool,
    /// Record a route to this directory while someone else drives (the camera topic and
    /// nav_msgs/Odometry on --odom-topic); "stop" on the order topic ends the drive and
    /// writes it. The node sends no command.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["target", "route"])]
    pub teach: Option<PathBuf>,
}

/// The servo's law and its watchdog, the same for `ros` and `replay`.
#[cfg(feature = "ros2")]
#[derive(Debug, Args)]
pub struct ServoArgs {
    /// Duration of step 1, seconds.
    #[arg(long, value_name = "SECONDS")]
    pub tau: Option<f64>,
    /// Control law, over the config's `robot.law` (a robot runs the robust law unless
    /// `paper` is asked for).
    #[arg(long, default_value = "robust")]
    pub law: LawArg,
    /// Tensor estimator, over the config's `robot.estimator` (matched images always hold
    /// some wrong matches: msac).
    #[arg(long, default_value = "msac")]
    pub estimator: EstimatorArg,
    /// What the paper's law takes for the initial heading, degrees (0 works: §5.1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub phi1_deg: f64,
    /// A gap this long without an image while moving is a period without one: the
    /// fail-safe holds the last command for `robot.failsafe.hold_s`, then stops (one zero Twist).
    #[arg(long, default_value_t = 1.0)]
    pub image_timeout: f64,
}

#[cfg(feature = "ros2")]
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The bag: an .mcap or .db3 file, or a rosbag2 folder.
    pub bag: PathBuf,
    /// TOML file whose [robot] table (law, estimator, msac, limits, premotion, failsafe,
    /// camera, frontend; docs/configuration.md) sets the servo node; a [sim] table beside it
    /// is the simulator's and not read; flags override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Camera preset (with --config, the file's camera unless given).
    #[arg(long)]
    pub camera: Option<CameraArg>,
    /// The camera from a calibration file (see `omniservo camera`), over --config's.
    #[arg(long, value_name = "FILE", conflicts_with = "camera")]
    pub calibration: Option<PathBuf>,
    /// Target image (PNG, JPEG or PGM). Without it and --target-stamp: the recording's own
    /// target (`omniservo ros --record`), or its "teach" order.
    #[arg(long, value_name = "FILE", conflicts_with = "target_stamp")]
    pub target: Option<PathBuf>,
    /// The bag's image with this header stamp (seconds) is the target.
    #[arg(long, value_name = "SECONDS")]
    pub target_stamp: Option<f64>,
    /// Images stamped before this are skipped, seconds.
    #[arg(long, value_name = "SECONDS")]
    pub start_stamp: Option<f64>,
    /// Topic of the camera images (sensor_msgs/Image or sensor_msgs/CompressedImage).
    #[arg(long, default_value = "/camera/image_raw")]
    pub image_topic: String,
    /// Topic of the orders ("teach", "stop") the node took.
    #[arg(long, default_value = "/omniservo/command")]
    pub command_topic: String,
    /// Topic of the odometry, drawn beside the node's belief (never used for control).
    #[arg(long, default_value = "/odom")]
    pub odom_topic: String,
    /// Repeat this route (`omniservo teach --out`, `ros --teach`) against the bag's images,
    /// as `omniservo ros --route` would have, instead of homing.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["target", "target_stamp", "teach"])]
    pub route: Option<PathBuf>,
    /// With --route: drive it from its end back to its start.
    #[arg(long, requires = "route")]
    pub reverse: bool,
    /// With --route: join it from the first image (the bag starts anywhere near it).
    #[arg(long, requires = "route")]
    pub join: bool,
    /// Build a route from the bag's drive (its images and odometry), as `omniservo ros
    /// --teach` would have, into this directory; the bag's end (or its "stop") ends it.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["target", "target_stamp"])]
    pub teach: Option<PathBuf>,
    #[command(flatten)]
    pub servo: ServoArgs,
    /// Write DIR/commands.csv, DIR/status.jsonl, and (homing) the figures, summary and
    /// report of `simulate --out`.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[cfg(feature = "ros2")]
#[derive(Debug, Args)]
pub struct RosSimArgs {
    #[command(flatten)]
    pub net: RosNetworkArgs,
    /// Start pose X,Y,PHI_DEG in the target frame.
    #[arg(long, value_name = "X,Y,PHI_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub start: StartArg,
    /// The world to render (docs/worlds.md) instead of the configuration's room.
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// Images per simulated second.
    #[arg(long, default_value_t = 10.0)]
    pub camera_hz: f64,
    /// Unicycle integration steps per simulated second.
    #[arg(long, default_value_t = 100.0)]
    pub rate_hz: f64,
    /// Seconds to wait for a command before sending the same image again (lockstep; keep it
    /// under the node's --image-timeout), or the base's command timeout (real time).
    #[arg(long, default_value_t = 0.3)]
    pub reply_timeout: f64,
    /// Pace by the wall clock instead of lockstep.
    #[arg(long)]
    pub realtime: bool,
    /// Leave after this many seconds without a command once commands have come.
    #[arg(long, default_value_t = 3.0)]
    pub quit_after: f64,
    /// Leave after this much simulated time in any case, seconds.
    #[arg(long, default_value_t = 600.0)]
    pub max_time: f64,
}

#[derive(Debug, Args)]
pub struct TrackArgs {
    /// Folder of PNG/JPEG/PGM images, taken in file-name order (other files are ignored).
    pub dir: PathBuf,
    /// Projection centre of the images, U0,V0 (pixels, top-left pixel centre at (0, 0)):
    /// bearings θ = atan2(u − u0, v − v0). Needed unless --config gives a camera model.
    #[arg(long, visible_alias = "center", value_name = "U0,V0", value_parser = parse_pair)]
    pub centre: Option<[f64; 2]>,
    /// TOML whose `[robot.camera]` is the calibration: bearings through
    /// the full model (distortion, image axes), its centre unless --centre is given.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// The camera from a calibration file (see `omniservo camera`): bearings through its
    /// model, as with --config.
    #[arg(long, value_name = "FILE", conflicts_with = "config")]
    pub calibration: Option<PathBuf>,
    /// Which frame is the target image: "first", "last" or a 0-based index.
    #[arg(long, default_value = "last")]
    pub target: String,
    /// Features only between these distances from the centre, pixels (the mirror's ring).
    #[arg(long, value_name = "R0,R1", value_parser = parse_pair)]
    pub radii: Option<[f64; 2]>,
    /// Corners detected in the first frame, at most.
    #[arg(long, default_value_t = 100)]
    pub max_corners: usize,
    /// How features are followed: tracked frame to frame (LK), or matched afresh in every
    /// frame against the first (descriptors and ratio test; §5.2's SIFT comparison).
    #[arg(long, default_value = "track")]
    pub features: FeatureArg,
    /// Estimator.
    #[arg(long, default_value = "msac")]
    pub estimator: EstimatorArg,
    /// Time between frames for the controller, seconds.
    #[arg(long, default_value_t = 0.1)]
    pub dt: f64,
    /// Print exactly one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write OUT/tracks.csv and OUT/estimates.csv.
    #[arg(long, value_name = "OUT")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A pose X,Y,PHI_DEG to render (repeatable).
    #[arg(long = "pose", value_name = "X,Y,PHI_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub poses: Vec<StartArg>,
    /// Trajectory start (with --to and --frames): poses interpolated linearly.
    #[arg(long, value_name = "X,Y,PHI_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub from: Option<StartArg>,
    /// Trajectory end.
    #[arg(long, value_name = "X,Y,PHI_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub to: Option<StartArg>,
    /// Frames along the trajectory, ends included.
    #[arg(long, default_value_t = 10)]
    pub frames: usize,
    /// Camera preset.
    #[arg(long, default_value = "hyper")]
    pub camera: CameraArg,
    /// The camera from a calibration file (see `omniservo camera`), instead of the preset.
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
    /// Rays per pixel along each axis where a pixel straddles a texture edge, an occlusion or
    /// the mirror's rim (antialiasing; other pixels take one ray's gray).
    #[arg(long, default_value_t = 3)]
    pub samples: u32,
    /// Folder for frame_0000.png, frame_0001.png, … and poses.csv.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A world file (docs/worlds.md, e.g. worlds/office.toml) instead of the reference room.
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// CSV of points in the first frame (columns id,u,v): writes DIR/truth.csv with their
    /// exact positions in every frame (frame,id,u,v; absent when hidden or out of view).
    #[arg(long, value_name = "CSV")]
    pub truth: Option<PathBuf>,
}

/// Named sets of starts for `sweep`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StartSet {
    /// The four starts of Table 1.
    Table1,
    /// x ∈ {−6, −3, 0, 3, 6} m, y ∈ {−15, −10, −5} m, φ ∈ {−45°, −30°, …, 45°}: 105 starts.
    Grid,
    /// 2–20 m from the target in every direction (30° steps), every heading (30° steps),
    /// inside the room.
    Wide,
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// Which starts (default: the Table 1 starts, or only --start when it is given; with both,
    /// --start is added to the set).
    #[arg(long)]
    pub starts: Option<StartSet>,
    /// Seeds per start: --seed, --seed + 1, …
    #[arg(long, default_value_t = 1)]
    pub seeds: u64,
    /// Only the K-th of N disjoint slices of the study (K from 0: every N-th run from the
    /// K-th); `sweep merge` puts the slices' --out folders together.
    #[arg(long, value_name = "K/N", value_parser = crate::shard::parse_shard)]
    pub shard: Option<crate::shard::Shard>,
    #[command(flatten)]
    pub sim: SimulateArgs,
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Where compare.json, compare.md, figures/ and report.html go.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The laws compared, in the tables' order (default: paper, robust, pbvs, epipolar,
    /// homography).
    #[arg(long, value_delimiter = ',')]
    pub laws: Vec<LawArg>,
    /// The scenarios and claims, as TOML (default: the built-in list; see
    /// --print-scenarios).
    #[arg(long, value_name = "FILE")]
    pub scenarios: Option<PathBuf>,
    /// Only the scenarios of these names.
    #[arg(long, value_delimiter = ',', value_name = "NAME")]
    pub only: Vec<String>,
    /// Print the built-in scenario file (a start for one's own) and exit.
    #[arg(long)]
    pub print_scenarios: bool,
}

#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Combine the --out folders of `sweep --shard K/N` into what the whole study writes
    /// (sweep.csv in the study's order, sweep.json, figures).
    Merge(MergeArgs),
    /// Repeats of a route (`omniservo teach --out`) over starts within 1 m of it at any
    /// heading, directions, speeds, image noise and light: sweep.csv, sweep.json and a table
    /// per condition (docs/teach-repeat.md, "Studies").
    Repeat(SweepRepeatArgs),
}

/// A direction of travel along a route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DirectionArg {
    Forward,
    Reverse,
}

#[derive(Debug, Args)]
pub struct SweepRepeatArgs {
    /// The route directory.
    pub route: PathBuf,
    /// The world to repeat in; default: the one the route was taught in.
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// Starts drawn within 1 m of the route at any heading, clear of walls and boxes by
    /// 0.3 m, per direction; 0: the route's own start alone.
    #[arg(long, default_value_t = 0)]
    pub starts: usize,
    /// Directions of travel.
    #[arg(long, value_delimiter = ',', default_value = "forward")]
    pub directions: Vec<DirectionArg>,
    /// Cruise speeds, m/s.
    #[arg(long, value_delimiter = ',', default_value = "0.5")]
    pub speeds: Vec<f64>,
    /// Gaussian sensor noise of the repeat's images, gray levels.
    #[arg(long, value_delimiter = ',', default_value = "0")]
    pub image_noise: Vec<f64>,
    /// Brightness of the repeat's images against the taught ones.
    #[arg(long, value_delimiter = ',', default_value = "1")]
    pub illumination: Vec<f64>,
    /// Seed of the starts' draw and of the image noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Antialiasing rays per pixel and axis.
    #[arg(long, default_value_t = 3)]
    pub samples: u32,
    /// Print exactly one JSON document (summary, tables and runs) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write sweep.csv (streamed, a row per repeat), sweep.json and, with --starts, the
    /// starts over the plan (starts.png, .svg) to DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The slices' folders (each written by `sweep --shard K/N --out DIR`), in any order.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Folder for the whole study's sweep.csv, sweep.json and figures.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print exactly one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct CameraArgs {
    /// The calibration file; its format is found from its content.
    pub file: PathBuf,
    /// The camera of a file of several (Kalibr: cam0 unless given).
    #[arg(long, value_name = "NAME")]
    pub camera_name: Option<String>,
    /// CSV with columns u, v: writes u,v,x,y,z,theta, each pixel's unit ray in the optical
    /// frame (x along u, y along v, z along the optical axis) and its bearing (radians).
    #[arg(long, value_name = "CSV", conflicts_with = "rays")]
    pub pixels: Option<PathBuf>,
    /// CSV with columns x, y, z (optical frame): writes x,y,z,u,v, empty u, v where the ray
    /// is not seen.
    #[arg(long, value_name = "CSV")]
    pub rays: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct CentreArgs {
    /// Images of the camera (any scene; several show the rim best), all of one size.
    #[arg(required = true, value_name = "IMAGES")]
    pub images: Vec<PathBuf>,
    /// Where to start looking, U0,V0 pixels (the image's centre by default).
    #[arg(long, value_name = "U0,V0", value_parser = parse_pair)]
    pub guess: Option<[f64; 2]>,
    /// Print the estimate as JSON: {"centre": [u0, v0], "sigma": [su, sv], …}.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct EstimateArgs {
    /// CSV with columns initial,current,target (bearings) or u1,v1,u2,v2,u3,v3 (pixels).
    pub file: PathBuf,
    /// Bearings are in degrees, not radians.
    #[arg(long)]
    pub degrees: bool,
    /// Projection centre for pixel columns, U0,V0.
    #[arg(long, visible_alias = "center", value_name = "U0,V0", value_parser = parse_pair)]
    pub centre: Option<[f64; 2]>,
    /// Pixel columns through this calibration file's camera model (see `omniservo camera`)
    /// instead of about --centre.
    #[arg(long, value_name = "FILE", conflicts_with = "centre")]
    pub calibration: Option<PathBuf>,
    /// Estimator (msac is robust to wrong correspondences).
    #[arg(long, default_value = "msac")]
    pub estimator: EstimatorArg,
    /// MSAC inlier threshold on the angular residual, radians.
    #[arg(long, value_name = "RAD")]
    pub threshold: Option<f64>,
    /// Print exactly one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A folder written by `omniservo simulate --out DIR`.
    pub dir: PathBuf,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CameraArg {
    Hyper,
    Para,
    Fisheye,
    /// The paper's robot camera (§5.3): hypercatadioptric, 800×600, centre (404, 316).
    Robot,
}

impl CameraArg {
    /// The simulator's preset of that name.
    pub fn preset(self) -> omniservo::CameraPreset {
        use omniservo::CameraPreset;
        match self {
            Self::Hyper => CameraPreset::Hyper,
            Self::Para => CameraPreset::Para,
            Self::Fisheye => CameraPreset::Fisheye,
            Self::Robot => CameraPreset::Robot,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Phi1Arg {
    /// The true initial heading (Table 1's first block).
    Known,
    /// φ1 = 0 (Table 1's second block).
    Zero,
    /// From the first tensor after the pre-motion, as on a robot.
    Estimated,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FeatureArg {
    /// Pyramidal Lucas–Kanade tracking from frame to frame.
    Track,
    /// Descriptor matching of every frame against the first.
    Match,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MeasureArg {
    /// Scene points projected through the camera.
    Points,
    /// The room rendered at every control period, features matched and tracked.
    Images,
}

/// Where a points run's features lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SceneArg {
    /// On the reference room's four walls.
    Walls,
    /// All on the far wall: a planar scene.
    Wall,
    /// Anywhere over the floor plan: no dominant plane.
    Scattered,
}

impl SceneArg {
    pub fn kind(self) -> omniservo_sim::SceneKind {
        match self {
            Self::Walls => omniservo_sim::SceneKind::Walls,
            Self::Wall => omniservo_sim::SceneKind::Wall,
            Self::Scattered => omniservo_sim::SceneKind::Scattered,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LawArg {
    /// The paper's two-step sliding-mode law (Table 1).
    Paper,
    /// Localize from the images, align, drive, rotate: any heading, floor-level accuracy.
    Robust,
    /// A peer: position-based, the posture law of Aicardi et al. on the same localizer's pose.
    Pbvs,
    /// A peer: epipole-based, the epipoles onto the target's axis, then the features along it.
    Epipolar,
    /// A peer: homography-based, the dominant plane's homography gives the pose; turn,
    /// straight, turn.
    Homography,
}

impl LawArg {
    /// The law of that name.
    pub fn kind(self) -> omniservo_sim::LawKind {
        match self {
            Self::Paper => omniservo_sim::LawKind::Paper,
            Self::Robust => omniservo_sim::LawKind::Robust,
            Self::Pbvs => omniservo_sim::LawKind::Pbvs,
            Self::Epipolar => omniservo_sim::LawKind::Epipolar,
            Self::Homography => omniservo_sim::LawKind::Homography,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EstimatorArg {
    Linear,
    Calibrated,
    /// Robust: MSAC + LO around the calibrated 5-point solver.
    Msac,
}

impl EstimatorArg {
    /// The estimator of that name.
    pub fn estimator(self) -> omniservo::Estimator {
        use omniservo::Estimator;
        match self {
            Self::Linear => Estimator::Linear,
            Self::Calibrated => Estimator::Calibrated,
            Self::Msac => Estimator::Msac,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TensorArg {
    /// Estimated from simulated images.
    Images,
    /// From the true poses, eq. (3): an oracle for analysis.
    Oracle,
}

/// A start pose typed as X,Y,PHI_DEG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartArg {
    pub x: f64,
    pub y: f64,
    pub phi_deg: f64,
}

pub fn parse_start(s: &str) -> Result<StartArg, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected X,Y,PHI_DEG (three comma-separated numbers), got {} value(s)",
            parts.len()
        ));
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("'{p}' is not a finite number"))?;
    }
    Ok(StartArg {
        x: v[0],
        y: v[1],
        phi_deg: v[2],
    })
}

/// Two numbers typed as A,B.
pub fn parse_pair(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 2 {
        return Err(format!(
            "expected two comma-separated numbers, got {} value(s)",
            parts.len()
        ));
    }
    let mut v = [0.0; 2];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("'{p}' is not a finite number"))?;
    }
    Ok(v)
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// One start pose, X,Y,PHI_DEG (metres, metres, degrees), e.g. --start=-5,-12,-30.
    #[arg(long, value_name = "X,Y,PHI_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub start: Option<StartArg>,
    /// Camera preset.
    #[arg(long)]
    pub camera: Option<CameraArg>,
    /// The camera from a calibration file (OpenCV cv::omnidir YAML or XML, Kalibr camchain,
    /// our TOML; see `omniservo camera`), replacing the preset and the config's camera.
    #[arg(long, value_name = "FILE", conflicts_with = "camera")]
    pub calibration: Option<PathBuf>,
    /// Image noise, standard deviation in pixels per coordinate.
    #[arg(long, value_name = "PX", allow_negative_numbers = true)]
    pub noise_px: Option<f64>,
    /// The noise's correlation time: each feature's error drifts as a tracker's does
    /// (0: white, drawn afresh each period).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub noise_correlation: Option<f64>,
    /// Number of scene points.
    #[arg(long, value_name = "N")]
    pub points: Option<usize>,
    /// Where the scene points lie (with --measure points; rendered images keep the room).
    #[arg(long)]
    pub scene: Option<SceneArg>,
    /// Seed of the scene and of the noise.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Duration of step 1 of the paper's law, seconds.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub tau: Option<f64>,
    /// Control period, seconds.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// What the paper's law knows of the initial heading φ1. `simulate` takes a list
    /// (`known,zero`: Table 1's two blocks in one process), a run per value with --start;
    /// `sweep` takes one.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    pub phi1: Vec<Phi1Arg>,
    /// Control law: the paper's, ours (docs/robust-law.md), or a peer (docs/peers.md). With
    /// any law but `paper` the estimator defaults to msac.
    #[arg(long)]
    pub law: Option<LawArg>,
    /// Tensor estimator.
    #[arg(long)]
    pub estimator: Option<EstimatorArg>,
    /// Where the tensor comes from.
    #[arg(long)]
    pub tensor: Option<TensorArg>,
    /// What the current view is measured with: projected points (correspondences known) or
    /// rendered images (matched once, then tracked). With `images` the estimator defaults
    /// to msac and the pre-motion to 1 m.
    #[arg(long)]
    pub measure: Option<MeasureArg>,
    /// Sensor noise of rendered images, gray levels (with --measure images).
    #[arg(long, value_name = "SIGMA", allow_negative_numbers = true)]
    pub image_noise: Option<f64>,
    /// Brightness of the run's views relative to the target image, e.g. 0.8 (with --measure
    /// images).
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub illumination: Option<f64>,
    /// Fraction of all correspondences that are wrong, added to the true ones (fault).
    #[arg(long, value_name = "F")]
    pub outliers: Option<f64>,
    /// Fraction of the real features mismatched in one view (fault).
    #[arg(long, value_name = "F")]
    pub mismatches: Option<f64>,
    /// Probability that a feature is missing from a frame (fault).
    #[arg(long, value_name = "P")]
    pub dropout: Option<f64>,
    /// Probability that a frame never arrives (fault).
    #[arg(long, value_name = "P")]
    pub dropped_frames: Option<f64>,
    /// Age of the image the controller acts on, seconds (fault).
    #[arg(long, value_name = "SECONDS")]
    pub latency: Option<f64>,
    /// Error of the projection centre used for bearings, pixels, DU,DV (fault).
    #[arg(long, visible_alias = "center-error", value_name = "DU,DV", value_parser = parse_pair, allow_hyphen_values = true)]
    pub centre_error: Option<[f64; 2]>,
    /// Relative error of ξ used for bearings, e.g. 0.1 (fault).
    #[arg(long, value_name = "REL", allow_negative_numbers = true)]
    pub xi_error: Option<f64>,
    /// Error of the controller's φ1, degrees (fault).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub phi1_error: Option<f64>,
    /// Boundary layer ε of the paper's law: sign(s) becomes sat(s/ε), no chattering
    /// (`law.boundary_layer`; off by default, as the paper).
    #[arg(long, value_name = "EPS")]
    pub boundary_layer: Option<f64>,
    /// |v| limit, m/s.
    #[arg(long, value_name = "M_S")]
    pub v_max: Option<f64>,
    /// |ω| limit, rad/s.
    #[arg(long, value_name = "RAD_S")]
    pub omega_max: Option<f64>,
    /// |dv/dt| limit, m/s².
    #[arg(long, value_name = "M_S2")]
    pub accel_max: Option<f64>,
    /// |dω/dt| limit, rad/s².
    #[arg(long, value_name = "RAD_S2")]
    pub alpha_max: Option<f64>,
    /// TOML file setting any parameter ([robot], [sim]; docs/configuration.md);
    /// flags override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Print exactly one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write each run's time series (CSV), a summary (JSON), the figures (SVG, PNG) and
    /// report.html into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `omniservo teach`.
#[derive(Debug, Args)]
pub struct TeachArgs {
    /// CSV of waypoints with columns x,y (metres, the world frame): the robot starts on the
    /// first facing the second and stops on the last.
    #[arg(long, value_name = "CSV")]
    pub path: PathBuf,
    /// The route directory to write.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The world (docs/worlds.md); default: the reference room.
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// The operator's cruise speed, m/s.
    #[arg(long, default_value_t = 0.5)]
    pub speed: f64,
    /// Camera preset.
    #[arg(long, default_value = "hyper")]
    pub camera: CameraArg,
    /// A key image at least every this many metres.
    #[arg(long, default_value_t = 1.0)]
    pub key_distance: f64,
    /// ... and every this many degrees of turn.
    #[arg(long, default_value_t = 25.0)]
    pub key_turn_deg: f64,
    /// Antialiasing rays per pixel and axis.
    #[arg(long, default_value_t = 3)]
    pub samples: u32,
}

/// `omniservo repeat`.
#[derive(Debug, Args)]
pub struct RepeatArgs {
    /// The route directory (`omniservo teach --out`).
    pub route: PathBuf,
    /// The true start X,Y,PHI_DEG (the world frame); default: the route's start.
    #[arg(long, value_name = "X,Y,PHI_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub start: Option<StartArg>,
    /// Drive the route from its end back to its start.
    #[arg(long)]
    pub reverse: bool,
    /// The world to repeat in; default: the one the route was taught in (route.json's
    /// source).
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// Gaussian sensor noise of the repeat's images, gray levels.
    #[arg(long, default_value_t = 0.0)]
    pub image_noise: f64,
    /// Brightness of the repeat's images against the taught ones.
    #[arg(long, default_value_t = 1.0)]
    pub illumination: f64,
    /// Cruise speed, m/s.
    #[arg(long, default_value_t = 0.5)]
    pub speed: f64,
    /// Seed of the image noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Antialiasing rays per pixel and axis.
    #[arg(long, default_value_t = 3)]
    pub samples: u32,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write repeat.csv, result.json, the figures (plan, cross_track, features; PNG and
    /// SVG) and report.html to DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `omniservo route`.
#[derive(Debug, Args)]
pub struct RouteArgs {
    /// The route directory.
    pub route: PathBuf,
    /// Draw the route's plan (over its world when the world file is found) to this PNG.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// The world to draw under the plan; default: route.json's source.
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
}
