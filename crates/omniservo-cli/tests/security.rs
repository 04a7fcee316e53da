//! SROS2 on the nodes (docs/ros2.md, "Securing the robot"): keystores written by `omniservo
//! keystore` in SROS2's layout and checked by the OpenSSL command line; a node refusing a
//! missing or invalid enclave in one line; and, in a network namespace of the test's own
//! (its loopback at Linux's MTU, 65 536), the secure pair reaching the target
//! with nothing readable on the wire, while an identity of another CA, an identity without the
//! command topic, and an unauthenticated Cyclone DDS participant cannot move the robot —
//! the same Cyclone participant driving an open `ros-sim` as the positive control.
//!
//! The namespace needs root (CAP_NET_ADMIN); without it the namespace tests say so and pass,
//! except in CI (`CI` set), where they fail.

mod nodes;

use nodes::{bin, finish};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-sec-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(o: &Output) -> Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// A keystore for `domain` with the servo's and the robot's enclaves.
fn keystore(dir: &Path, domain: &str) -> PathBuf {
    let ks = dir.join("keystore");
    let k = ks.to_str().unwrap();
    ok(&run(&["keystore", "create", k, "--domain", domain]));
    for e in ["/omniservo/servo", "/omniservo/robot"] {
        ok(&run(&["keystore", "enclave", k, e, "--domain", domain]));
    }
    ks
}

fn openssl(args: &[&str]) -> Output {
    Command::new("openssl")
        .args(args)
        .output()
        .expect("the openssl command")
}

#[test]
fn a_keystore_has_sros2s_layout_and_openssl_verifies_it() {
    let d = tmp("layout");
    let ks = keystore(&d, "0");
    for f in [
        "public/ca.cert.pem",
        "public/identity_ca.cert.pem",
        "public/permissions_ca.cert.pem",
        "private/ca.key.pem",
        "private/identity_ca.key.pem",
        "private/permissions_ca.key.pem",
        "enclaves/governance.xml",
        "enclaves/governance.p7s",
    ] {
        assert!(ks.join(f).is_file(), "{f}");
    }
    let ca = ks.join("public/permissions_ca.cert.pem");
    let ca = ca.to_str().unwrap();
    for e in ["omniservo/servo", "omniservo/robot"] {
        let dir = ks.join("enclaves").join(e);
        for f in [
            "cert.pem",
            "key.pem",
            "identity_ca.cert.pem",
            "permissions_ca.cert.pem",
            "governance.p7s",
            "permissions.xml",
            "permissions.p7s",
        ] {
            assert!(dir.join(f).is_file(), "{e}/{f}");
        }
        let cert = dir.join("cert.pem");
        let o = openssl(&["verify", "-CAfile", ca, cert.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
        let o = openssl(&["x509", "-in", cert.to_str().unwrap(), "-noout", "-subject"]);
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("CN = /{e}")));
        for doc in [dir.join("permissions.p7s"), dir.join("governance.p7s")] {
            let o = openssl(&[
                "smime",
                "-verify",
                "-in",
                doc.to_str().unwrap(),
                "-CAfile",
                ca,
            ]);
            assert!(
                o.status.success(),
                "{}: {}",
                doc.display(),
                String::from_utf8_lossy(&o.stderr)
            );
        }
    }
    let perms =
        std::fs::read_to_string(ks.join("enclaves/omniservo/robot/permissions.xml")).unwrap();
    let publish = &perms[perms.find("<publish>").unwrap()..perms.find("</publish>").unwrap()];
    assert!(
        !publish.contains("cmd_vel"),
        "the robot may not command itself"
    );
}

#[test]
fn keystore_mistakes_are_refused_in_one_line() {
    let d = tmp("mistakes");
    let ks = keystore(&d, "0");
    let k = ks.to_str().unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["keystore", "create", k], "already a keystore"),
        (
            &["keystore", "enclave", d.to_str().unwrap(), "/a"],
            "not a keystore",
        ),
        (&["keystore", "enclave", k, "servo"], "enclave name 'servo'"),
        (
            &["keystore", "enclave", k, "/x", "--publish", "cmd_vel"],
            "topic 'cmd_vel'",
        ),
    ];
    for (args, says) in cases {
        let o = run(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `ros-sim` under `Enforce` with the keystore `ks` as the environment gives it.
fn enforced_sim(ks: &Path, extra_env: &[(&str, &str)]) -> Output {
    let mut c = bin();
    c.args([
        "ros-sim",
        "--localhost",
        "--domain",
        "97",
        "--start",
        "0,-3,0",
        "--max-time",
        "0.5",
        "--realtime",
    ])
    .env("ROS_SECURITY_ENABLE", "true")
    .env("ROS_SECURITY_STRATEGY", "Enforce")
    .env("ROS_SECURITY_KEYSTORE", ks);
    for (k, v) in extra_env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn refused(o: &Output, says: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains(says), "expected '{says}' in: {err}");
}

/// `keystore enclave` for the robot on domain 97: a fresh identity where cert.pem is gone.
fn robot_enclave(ks: &Path) {
    ok(&run(&[
        "keystore",
        "enclave",
        ks.to_str().unwrap(),
        "/omniservo/robot",
        "--domain",
        "97",
    ]));
}

#[test]
fn enforce_refuses_a_missing_or_invalid_enclave_naming_the_file() {
    let d = tmp("enforce");
    let ks = keystore(&d, "97");
    let robot = ks.join("enclaves/omniservo/robot");
    refused(
        &enforced_sim(&ks, &[("ROS_SECURITY_ENCLAVE_OVERRIDE", "/nobody")]),
        "enclaves/nobody: missing",
    );
    // Another CA's identity in the robot's enclave.
    let other = keystore(&d.join("other"), "97");
    let servo_b = other.join("enclaves/omniservo/servo");
    std::fs::copy(servo_b.join("cert.pem"), robot.join("cert.pem")).unwrap();
    refused(
        &enforced_sim(&ks, &[]),
        "cert.pem: not signed by the identity CA",
    );
    // A fresh identity (no cert.pem: `keystore enclave` makes one), then another's key.
    std::fs::remove_file(robot.join("cert.pem")).unwrap();
    robot_enclave(&ks);
    std::fs::copy(servo_b.join("key.pem"), robot.join("key.pem")).unwrap();
    refused(&enforced_sim(&ks, &[]), "key.pem: not the key of cert.pem");
    std::fs::remove_file(robot.join("key.pem")).unwrap();
    refused(&enforced_sim(&ks, &[]), "key.pem: missing");
    // Permissions signed by another CA.
    std::fs::remove_file(robot.join("cert.pem")).unwrap();
    robot_enclave(&ks);
    std::fs::copy(
        servo_b.join("permissions.p7s"),
        robot.join("permissions.p7s"),
    )
    .unwrap();
    refused(
        &enforced_sim(&ks, &[]),
        "permissions.p7s: not signed by the permissions CA",
    );
    refused(
        &enforced_sim(&ks, &[("ROS_SECURITY_ENABLE", "yes")]),
        "ROS_SECURITY_ENABLE=yes",
    );
    // Permissive runs without security, and says so.
    let o = enforced_sim(&ks, &[("ROS_SECURITY_STRATEGY", "Permissive")]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("WITHOUT security"), "{err}");
}

/// A network namespace of the test's own, its loopback up at Linux's MTU (65 536, which
/// secured datagrams fit); removed on drop.
struct Netns(String);

impl Netns {
    fn new(tag: &str) -> Option<Netns> {
        let name = format!("omniservo-{tag}-{}", std::process::id());
        let made = Command::new("ip").args(["netns", "add", &name]).output();
        if !made.is_ok_and(|o| o.status.success()) {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI must run the security tests: `ip netns add` failed (root needed)"
            );
            eprintln!("skipped: cannot make a network namespace (needs root)");
            return None;
        }
        let ns = Netns(name);
        let up = ns
            .cmd("ip")
            .args(["link", "set", "lo", "up"])
            .output()
            .unwrap();
        assert!(
            up.status.success(),
            "{}",
            String::from_utf8_lossy(&up.stderr)
        );
        Some(ns)
    }

    fn cmd(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", &self.0]).arg(program);
        c
    }

    fn omniservo(&self, args: &[&str]) -> Child {
        self.cmd(env!("CARGO_BIN_EXE_omniservo"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        let _ = Command::new("ip").args(["netns", "del", &self.0]).output();
    }
}

/// The target image: the room from the origin, as ros-sim renders it.
fn target_png(dir: &Path) -> PathBuf {
    let out = dir.join("target");
    let o = run(&[
        "render",
        "--pose",
        "0,0,0",
        "--samples",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join("frame_0000.png")
}

fn sim_args<'a>(domain: &'a str, security: &[&'a str], max_time: &'a str) -> Vec<&'a str> {
    let mut a = vec![
        "ros-sim",
        "--localhost",
        "--domain",
        domain,
        "--start",
        "0,-3,0",
    ];
    a.extend(["--quit-after", "3", "--max-time", max_time]);
    a.extend(security);
    a
}

/// The secure servo drives the secure robot to the target as it does in the open, and a
/// capture of the wire meanwhile holds none of its commands and none of its images; the same
/// capture of an open pair holds them all (the positive control).
#[test]
fn the_secure_pair_reaches_the_target_with_nothing_readable_on_the_wire() {
    let Some(python) = nodes::interop_python("json") else {
        return;
    };
    let Some(ns) = Netns::new("pair") else { return };
    let d = tmp("pair");
    let ks = keystore(&d, "62");
    let target = target_png(&d);
    let k = ["--keystore", ks.to_str().unwrap()];
    for (secure, tag) in [(true, "secure"), (false, "open")] {
        let security: &[&str] = if secure { &k } else { &[] };
        let capture_file = d.join(format!("{tag}.bin"));
        let capture = ns
            .cmd(&python)
            .arg(repo().join("interop/capture.py"))
            .args(["lo", "14"])
            .arg(&capture_file)
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(300));
        let sim = ns.omniservo(&sim_args("62", security, "600"));
        let bag = d.join(format!("{tag}.mcap"));
        let mut node = vec!["ros", "--localhost", "--domain", "62", "--law", "robust"];
        node.extend(["--target", target.to_str().unwrap(), "--exit-when-finished"]);
        node.extend(["--record", bag.to_str().unwrap()]);
        node.extend(security);
        let (report, err) = finish(ns.omniservo(&node), Duration::from_secs(300));
        let report = report.unwrap_or_else(|| panic!("{tag}: the node gave no report: {err}"));
        let (sim, err) = finish(sim, Duration::from_secs(30));
        let sim = sim.unwrap_or_else(|| panic!("{tag}: the simulator gave no report: {err}"));
        eprintln!("{tag}: node {report}\n{tag}: sim {sim}");
        assert_eq!(report["phase"], "done", "{tag}: {report}");
        let e = sim["position_error_m"].as_f64().unwrap();
        assert!(
            e <= 0.01,
            "{tag}: ended {:.2} cm from the target",
            100.0 * e
        );
        let _ = capture.wait_with_output().unwrap();
        let wire = std::fs::read(&capture_file).unwrap();
        // Hundreds of megabytes: read once, not left behind.
        let _ = std::fs::remove_file(&capture_file);
        assert!(
            wire.len() > 1_000_000,
            "{tag}: captured {} bytes only",
            wire.len()
        );
        let twists = recorded_twists(&bag);
        assert!(
            twists.len() > 10,
            "{tag}: {} commands recorded",
            twists.len()
        );
        // Payloads: the commands and the images, hidden by security alone.
        let pixels = recorded_pixels(&bag);
        for needle in twists.iter().chain(&pixels).map(|t| t.as_slice()) {
            let found = wire.windows(needle.len()).any(|w| w == needle);
            assert_eq!(found, !secure, "{tag}: {needle:?} on the wire: {found}");
        }
        // Names stay readable under security too: the permissions documents travel in clear
        // in the handshake, and DDS Security has secure discovery endpoints for publications
        // and subscriptions but none for DCPSTopic, which RustDDS sends.
        for name in [&b"rt/cmd_vel"[..], b"geometry_msgs::msg::dds_::Twist_"] {
            let found = wire.windows(name.len()).any(|w| w == name);
            assert!(found || secure, "{tag}: {name:?} not on the open wire");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The serialized bodies (six little-endian f64) of the non-zero Twists a bag recorded.
fn recorded_twists(bag: &Path) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    omniservo_ros::bag::visit(bag, &mut |m| {
        if m.topic == "/cmd_vel" && m.data.len() >= 52 && m.data[4..52].iter().any(|&b| b != 0) {
            out.push(m.data[4..52].to_vec());
        }
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    out.truncate(20);
    out
}

/// From each of the first images a bag recorded, 64 pixels of varied values (none that
/// padding or a header could hold by chance).
fn recorded_pixels(bag: &Path) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    omniservo_ros::bag::visit(bag, &mut |m| {
        if m.topic == "/camera/image_raw" {
            let varied = m.data.windows(64).skip(m.data.len() / 2).find(|w| {
                let distinct: std::collections::HashSet<_> = w.iter().collect();
                distinct.len() >= 16
            });
            out.extend(varied.map(|w| w.to_vec()));
        }
        match out.len() < 5 {
            true => std::ops::ControlFlow::Continue(()),
            false => std::ops::ControlFlow::Break(()),
        }
    })
    .unwrap();
    assert!(
        !out.is_empty(),
        "no image with varied pixels in {}",
        bag.display()
    );
    out
}

/// The secure robot's report after `others` tried to command it for its whole run: 3 s by
/// the wall clock (`--realtime`; in lockstep a robot that no one commands never advances).
fn secure_robot_against(ns: &Netns, ks: &Path, domain: &str, others: impl FnOnce()) -> Value {
    let k = ["--keystore", ks.to_str().unwrap(), "--realtime"];
    let sim = ns.omniservo(&sim_args(domain, &k, "3"));
    others();
    let (sim, err) = finish(sim, Duration::from_secs(60));
    sim.unwrap_or_else(|| panic!("the simulator gave no report: {err}"))
}

fn did_not_move(sim: &Value) {
    assert_eq!(sim["commands"], 0, "{sim}");
    assert!(sim["final_x"].as_f64().unwrap().abs() < 1e-12, "{sim}");
    assert!(
        (sim["final_y"].as_f64().unwrap() + 3.0).abs() < 1e-12,
        "{sim}"
    );
}

/// A servo whose identity another CA signed authenticates with nobody: the robot does not
/// move. A servo of the right CA whose permissions lack the command topic is refused its
/// command writer and leaves, naming the topic.
#[test]
fn another_cas_identity_and_an_identity_without_the_command_topic_are_refused() {
    let Some(ns) = Netns::new("refused") else {
        return;
    };
    let d = tmp("refused");
    let ks = keystore(&d, "63");
    let other = keystore(&d.join("other"), "63");
    let target = target_png(&d);
    let servo = |keystore: &Path, enclave: &str| {
        let mut a = vec!["ros", "--localhost", "--domain", "63", "--law", "robust"];
        a.extend(["--target", target.to_str().unwrap(), "--exit-when-finished"]);
        a.extend([
            "--keystore",
            keystore.to_str().unwrap(),
            "--enclave",
            enclave,
        ]);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let mut stranger = None;
    let sim = secure_robot_against(&ns, &ks, "63", || {
        let args = servo(&other, "/omniservo/servo");
        let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        stranger = Some(ns.omniservo(&args));
    });
    let (_, err) = finish(stranger.unwrap(), Duration::from_secs(1));
    did_not_move(&sim);
    eprintln!("the stranger's log: {}", err.lines().last().unwrap_or(""));

    // Right CA, but granted only what a camera viewer needs.
    let k = ks.to_str().unwrap();
    ok(&run(&[
        "keystore",
        "enclave",
        k,
        "/viewer",
        "--domain",
        "63",
        "--node",
        "/omniservo/omniservo",
        "--subscribe",
        "/camera/image_raw",
        "--subscribe",
        "/omniservo/command",
        "--publish",
        "/omniservo/status",
    ]));
    let args = servo(&ks, "/viewer");
    let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let (report, err) = finish(ns.omniservo(&args), Duration::from_secs(30));
    assert!(report.is_none(), "the viewer ran: {report:?}");
    assert!(err.contains("cmd_vel"), "{err}");
    eprintln!("the viewer refused: {}", err.trim());
}

/// An unauthenticated Cyclone DDS participant publishing Twists and orders on the secure
/// domain moves neither the robot nor the servo; the same participant drives an open
/// `ros-sim` (the positive control), and stops an open servo.
#[test]
fn an_unauthenticated_cyclone_participant_cannot_command_the_secure_nodes() {
    let Some(python) = nodes::interop_python("cyclonedds") else {
        return;
    };
    let Some(ns) = Netns::new("cyclone") else {
        return;
    };
    let d = tmp("cyclone");
    let ks = keystore(&d, "64");
    let config = d.join("cyclonedds.xml");
    std::fs::write(
        &config,
        r#"<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces></General></Domain></CycloneDDS>"#,
    )
    .unwrap();
    let intruder = |domain: &str, order: &str| {
        let o = ns
            .cmd(&python)
            .arg(repo().join("interop/cyclone_peer.py"))
            .args(["intrude", "6", "0.4", "0.3", order])
            .env("CYCLONEDDS_URI", format!("file://{}", config.display()))
            .env("ROS_DOMAIN_ID", domain)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<Value>(&o.stdout).unwrap()
    };
    // The positive control: the open robot obeys the intruder.
    let open = ns.omniservo(&sim_args("65", &["--realtime"], "3"));
    let peer = intruder("65", "stop");
    let (open, err) = finish(open, Duration::from_secs(60));
    let open = open.unwrap_or_else(|| panic!("{err}"));
    eprintln!("open: {open}, intruder {peer}");
    assert!(open["commands"].as_u64().unwrap() > 0, "{open}");
    assert!(
        open["final_x"].as_f64().unwrap().abs() > 0.01
            || (open["final_y"].as_f64().unwrap() + 3.0).abs() > 0.01,
        "{open}"
    );
    assert!(peer["images"].as_u64().unwrap() > 0, "{peer}");

    let mut peer = Value::Null;
    let sim = secure_robot_against(&ns, &ks, "64", || peer = intruder("64", "stop"));
    eprintln!("secure: {sim}, intruder {peer}");
    did_not_move(&sim);
    assert_eq!(peer["images"], 0, "the intruder read images: {peer}");
    assert_eq!(peer["odometry"], 0, "the intruder read odometry: {peer}");

    // Orders: an open servo takes "stop" and leaves; the secure one takes none.
    let target = target_png(&d);
    for (domain, secure) in [("65", false), ("64", true)] {
        let mut a = vec!["ros", "--localhost", "--domain", domain];
        a.extend(["--target", target.to_str().unwrap(), "--exit-when-finished"]);
        if secure {
            a.extend(["--keystore", ks.to_str().unwrap()]);
        }
        let servo = ns.omniservo(&a);
        std::thread::sleep(Duration::from_millis(500));
        intruder(domain, "stop");
        let (report, err) = finish(servo, Duration::from_secs(3));
        match secure {
            false => assert_eq!(report.expect(&err)["phase"], "stopped"),
            true => assert!(
                report.is_none(),
                "the secure servo took the order: {report:?}"
            ),
        }
    }
}

/// Debian's Cyclone DDS security plugins, which the authenticated peer loads.
const CYCLONE_PLUGINS: &str = "/usr/lib/x86_64-linux-gnu/libddsc0debian";

/// `interop/secure_peer` built against Debian's Cyclone DDS (idlc, gcc, libddsc) in `dir`;
/// `None` outside CI on a machine without them (`.ci/run` installs `cyclonedds-dev`).
fn secure_cyclone_peer(dir: &Path) -> Option<PathBuf> {
    let src = repo().join("interop/secure_peer");
    let present = Path::new(CYCLONE_PLUGINS)
        .join("libdds_security_auth.so")
        .is_file()
        && Command::new("idlc").arg("-v").output().is_ok();
    if !present {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must run the Cyclone DDS security peer: no idlc or {CYCLONE_PLUGINS}"
        );
        eprintln!("skipped: no Debian Cyclone DDS (apt install cyclonedds-dev)");
        return None;
    }
    let idl = Command::new("idlc")
        .current_dir(dir)
        .arg(src.join("twist.idl"))
        .output()
        .unwrap();
    assert!(
        idl.status.success(),
        "{}",
        String::from_utf8_lossy(&idl.stderr)
    );
    let exe = dir.join("secure_peer");
    let cc = Command::new("cc")
        .current_dir(dir)
        .args(["-O1", "-Wall", "-Werror", "-I."])
        .arg(src.join("secure_peer.c"))
        .args(["twist.c", "-lddsc", "-o"])
        .arg(&exe)
        .output()
        .unwrap();
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    Some(exe)
}

/// Cyclone DDS's configuration of an SROS2 enclave, as rmw_cyclonedds writes it from
/// ROS_SECURITY_*: the three plugins and the enclave's six files; loopback only, with a
/// participant index so that RustDDS's unicast discovery finds it, and the handshake's
/// optional fields (RustDDS requires `dh1` in the reply).
fn cyclone_security_config(enclave: &Path) -> String {
    let f = |name: &str| format!("file:{}", enclave.join(name).display());
    let lib = |name: &str| format!("{CYCLONE_PLUGINS}/libdds_security_{name}.so");
    format!(
        r#"<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces></General>
<Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery>
<Security>
<Authentication><Library initFunction="init_authentication" finalizeFunction="finalize_authentication" path="{auth}"/>
<IdentityCertificate>{cert}</IdentityCertificate><IdentityCA>{ica}</IdentityCA><PrivateKey>{key}</PrivateKey>
<IncludeOptionalFields>true</IncludeOptionalFields></Authentication>
<AccessControl><Library initFunction="init_access_control" finalizeFunction="finalize_access_control" path="{ac}"/>
<Governance>{gov}</Governance><PermissionsCA>{pca}</PermissionsCA><Permissions>{perm}</Permissions></AccessControl>
<Cryptographic><Library initFunction="init_crypto" finalizeFunction="finalize_crypto" path="{crypto}"/></Cryptographic>
</Security>
<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing>
</Domain></CycloneDDS>"#,
        auth = lib("auth"),
        ac = lib("ac"),
        crypto = lib("crypto"),
        cert = f("cert.pem"),
        ica = f("identity_ca.cert.pem"),
        key = f("key.pem"),
        gov = f("governance.p7s"),
        pca = f("permissions_ca.cert.pem"),
        perm = f("permissions.p7s"),
    )
}

/// An authenticated Cyclone DDS participant (Debian's Cyclone DDS 0.10 and its security
/// plugins, `interop/secure_peer`) in an enclave granted `/cmd_vel` commands the secure robot.
/// It does not today: the handshake completes (with the patched RustDDS), but RustDDS drops
/// Cyclone's discovery as unprotected at the RTPS level and never gets a crypto handle for
/// its writer (docs/ros2.md, "Securing the robot", with the logs). Run it with `--ignored`
/// after a RustDDS upgrade.
#[test]
#[ignore = "RustDDS and Cyclone DDS 0.10 authenticate but match no endpoint: docs/ros2.md"]
fn an_authenticated_cyclone_participant_commands_the_secure_robot() {
    let d = tmp("cyclone-secure");
    let Some(peer) = secure_cyclone_peer(&d) else {
        return;
    };
    let Some(ns) = Netns::new("cyclone-secure") else {
        return;
    };
    let ks = keystore(&d, "66");
    let k = ks.to_str().unwrap();
    ok(&run(&[
        "keystore",
        "enclave",
        k,
        "/cyclone",
        "--domain",
        "66",
        "--publish",
        "/cmd_vel",
    ]));
    let config = d.join("cyclonedds.xml");
    std::fs::write(
        &config,
        cyclone_security_config(&ks.join("enclaves/cyclone")),
    )
    .unwrap();
    let mut out = None;
    let sim = secure_robot_against(&ns, &ks, "66", || {
        out = Some(
            ns.cmd(&peer)
                .args(["6", "0.4", "0.3"])
                .env("CYCLONEDDS_URI", format!("file://{}", config.display()))
                .env("ROS_DOMAIN_ID", "66")
                .output()
                .unwrap(),
        );
    });
    let out = out.unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let peer: Value = serde_json::from_slice(&out.stdout).unwrap();
    eprintln!("secure robot: {sim}, Cyclone peer {peer}");
    assert!(
        peer["matched"].as_u64().unwrap() > 0,
        "no reader matched: {peer} {err}"
    );
    assert!(sim["commands"].as_u64().unwrap() > 0, "{sim}");
}
