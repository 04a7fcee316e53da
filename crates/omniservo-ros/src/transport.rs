//! DDS plumbing shared by both nodes: a context (restricted to given networks when asked),
//! topics with the QoS that ROS 2 drivers use, and a background spinner.

use crate::security::Enclave;
use ros2_client::dds::rustdds::{
    DomainParticipantBuilder, DomainParticipantSecurityConfigFiles, Topic,
};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile,
    Subscription,
};
use serde::{de::DeserializeOwned, Serialize};
use std::net::IpAddr;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum RosError {
    #[error("ROS 2 setup: {0}")]
    Setup(String),
    #[error("topic name '{0}': {1}")]
    Name(String, String),
    #[error("{0}")]
    Input(String),
}

fn setup(e: impl std::fmt::Display) -> RosError {
    RosError::Setup(e.to_string())
}

/// Where and how a node joins the ROS 2 graph.
#[derive(Debug, Clone)]
pub struct Network {
    /// ROS_DOMAIN_ID.
    pub domain: u16,
    /// Only these interfaces (e.g. 127.0.0.1 for loopback); all when empty.
    pub only: Vec<IpAddr>,
    /// The SROS2 enclave to join in (DDS Security: authenticated, access-controlled,
    /// encrypted); none: an open participant.
    pub security: Option<Enclave>,
}

/// A node with a running spinner (discovery, parameters, rosout).
pub struct RosNode {
    pub node: Node,
    _spin: std::thread::JoinHandle<()>,
}

impl RosNode {
    pub fn new(name: &str, net: &Network) -> Result<Self, RosError> {
        let mut builder = DomainParticipantBuilder::new(net.domain);
        if !net.only.is_empty() {
            builder = builder.with_only_networks(net.only.iter().copied());
        }
        if let Some(enclave) = &net.security {
            // SROS2's keys are unencrypted: no password.
            let files = DomainParticipantSecurityConfigFiles::with_ros_default_names(
                &enclave.dir,
                String::new(),
            );
            builder = builder.builtin_security(files);
        }
        let context =
            Context::from_domain_participant(builder.build().map_err(setup)?).map_err(setup)?;
        let mut node = context
            .new_node(
                NodeName::new("/omniservo", name).map_err(setup)?,
                NodeOptions::new().enable_rosout(true),
            )
            .map_err(setup)?;
        let spinner = node.spinner().map_err(setup)?;
        let spin = std::thread::spawn(move || {
            let _ = smol::block_on(spinner.spin());
        });
        Ok(Self { node, _spin: spin })
    }

    pub fn publisher<M: Serialize>(
        &mut self,
        topic: &str,
        package: &str,
        kind: &str,
        qos: &QosProfile,
    ) -> Result<Publisher<M>, RosError> {
        let t = self.topic(topic, package, kind, qos)?;
        self.node.create_publisher(&t, None).map_err(setup)
    }

    pub fn subscription<M: DeserializeOwned + 'static>(
        &mut self,
        topic: &str,
        package: &str,
        kind: &str,
        qos: &QosProfile,
    ) -> Result<Subscription<M>, RosError> {
        let t = self.topic(topic, package, kind, qos)?;
        self.node.create_subscription(&t, None).map_err(setup)
    }

    fn topic(
        &self,
        topic: &str,
        package: &str,
        kind: &str,
        qos: &QosProfile,
    ) -> Result<Topic, RosError> {
        let name =
            Name::parse(topic).map_err(|e| RosError::Name(topic.into(), format!("{e:?}")))?;
        self.node
            .create_topic(&name, MessageTypeName::new(package, kind), qos)
            .map_err(setup)
    }
}

/// Commands and status: reliable, the last few kept.
pub fn reliable() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(std::time::Duration::from_millis(100)))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Camera images: the newest matters, an old one never (sensor-data profile).
pub fn sensor() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 2 })
}
