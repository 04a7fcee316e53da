//! The two XML documents of DDS Security (OMG DDS Security 1.1 §9.4.1.2, §9.4.1.3) as SROS2
//! writes them: the domain's governance (SROS2's default: no unauthenticated participants,
//! join access control, encrypted discovery, liveliness and topics, signed RTPS), and an
//! enclave's permissions, granting exactly the topics it is given.
//!
//! Topics are encrypted twice, as SROS2 sets them: each submessage
//! (`metadata_protection_kind`) and, inside it, each payload (`data_protection_kind`), which
//! the patched RustDDS encrypts whole before fragmenting (vendor/rustdds/PATCHES.md).

use super::SecurityError;

/// What an enclave may do: ROS topics it publishes and subscribes to, and the nodes whose
/// parameter services (and ROS 2's own topics: rosout, parameter events, the clock,
/// `ros_discovery_info`) it runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Grants {
    pub nodes: Vec<String>,
    pub publish: Vec<String>,
    pub subscribe: Vec<String>,
}

impl Grants {
    /// The grants of our two nodes under their SROS2 enclave names, on their default topics.
    pub fn builtin(enclave: &str) -> Option<Grants> {
        let g = |node: &str, publish: &[&str], subscribe: &[&str]| Grants {
            nodes: vec![node.into()],
            publish: publish.iter().map(|s| s.to_string()).collect(),
            subscribe: subscribe.iter().map(|s| s.to_string()).collect(),
        };
        match enclave {
            "/omniservo/servo" => Some(g(
                "/omniservo/omniservo",
                &["/cmd_vel", "/omniservo/status"],
                &["/camera/image_raw", "/omniservo/command", "/odom"],
            )),
            "/omniservo/robot" => Some(g(
                "/omniservo/omniservo_sim",
                &["/camera/image_raw", "/odom"],
                &["/cmd_vel"],
            )),
            _ => None,
        }
    }

    /// The DDS topic expressions granted: ROS topics as `rt/…` (ROS 2's topic mangling),
    /// then the infrastructure every node needs.
    fn dds_topics(&self) -> Result<(Vec<String>, Vec<String>), SecurityError> {
        let mut publish = vec![
            "ros_discovery_info".into(),
            "rt/rosout".into(),
            "rt/parameter_events".into(),
        ];
        let mut subscribe = vec![
            "ros_discovery_info".into(),
            "rt/parameter_events".into(),
            "rt/clock".into(),
        ];
        for node in &self.nodes {
            let n = node.trim_start_matches('/');
            publish.push(format!("rr/{n}/*Reply"));
            subscribe.push(format!("rq/{n}/*Request"));
        }
        for (ros, dds) in [
            (&self.publish, &mut publish),
            (&self.subscribe, &mut subscribe),
        ] {
            for t in ros {
                dds.push(dds_topic(t)?);
            }
        }
        Ok((publish, subscribe))
    }
}

/// `/cmd_vel` as DDS names it, `rt/cmd_vel`; `*` (every topic, SROS2's wildcard) as is.
fn dds_topic(ros: &str) -> Result<String, SecurityError> {
    if ros == "*" {
        return Ok("*".into());
    }
    let bad = |why: &str| SecurityError::Topic(ros.into(), why.into());
    let rest = ros
        .strip_prefix('/')
        .ok_or_else(|| bad("must be absolute (start with '/')"))?;
    if rest.is_empty() || rest.split('/').any(|t| t.is_empty()) {
        return Err(bad("empty name or token"));
    }
    if !rest
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "_/*?".contains(c))
    {
        return Err(bad(
            "letters, digits, '_', '/' and the wildcards '*' '?' only",
        ));
    }
    Ok(format!("rt/{rest}"))
}

/// The domain's governance: SROS2's default document for `domain`.
pub fn governance_xml(domain: u16) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id>{domain}</id>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"#
    )
}

/// The permissions of enclave `name` on `domain`, valid over `[not_before, not_after]`
/// (`YYYY-MM-DDThh:mm:ss`, UTC): one allow rule with `grants`, everything else denied.
pub fn permissions_xml(
    name: &str,
    domain: u16,
    grants: &Grants,
    not_before: &str,
    not_after: &str,
) -> Result<String, SecurityError> {
    let (publish, subscribe) = grants.dds_topics()?;
    let topics = |v: &[String]| -> String {
        v.iter()
            .map(|t| format!("              <topic>{t}</topic>\n"))
            .collect()
    };
    Ok(format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{name}">
      <subject_name>CN={name}</subject_name>
      <validity>
        <not_before>{not_before}</not_before>
        <not_after>{not_after}</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id>{domain}</id>
        </domains>
        <publish>
          <topics>
{pubs}          </topics>
        </publish>
        <subscribe>
          <topics>
{subs}          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"#,
        pubs = topics(&publish),
        subs = topics(&subscribe),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_servo_is_granted_its_topics_and_no_other() {
        let g = Grants::builtin("/omniservo/servo").unwrap();
        let x = permissions_xml(
            "/omniservo/servo",
            7,
            &g,
            "2026-01-01T00:00:00",
            "2036-01-01T00:00:00",
        )
        .unwrap();
        let publish = &x[x.find("<publish>").unwrap()..x.find("</publish>").unwrap()];
        let subscribe = &x[x.find("<subscribe>").unwrap()..x.find("</subscribe>").unwrap()];
        assert!(publish.contains("<topic>rt/cmd_vel</topic>"));
        assert!(!publish.contains("rt/camera/image_raw"));
        assert!(subscribe.contains("<topic>rt/camera/image_raw</topic>"));
        assert!(subscribe.contains("<topic>rt/omniservo/command</topic>"));
        assert!(!subscribe.contains("rt/cmd_vel"));
        assert!(publish.contains("rr/omniservo/omniservo/*Reply"));
        assert!(x.contains("<subject_name>CN=/omniservo/servo</subject_name>"));
        assert!(x.contains("<id>7</id>"));
        assert!(x.contains("<default>DENY</default>"));
    }

    #[test]
    fn the_robot_may_not_publish_commands() {
        let g = Grants::builtin("/omniservo/robot").unwrap();
        let x = permissions_xml("/omniservo/robot", 0, &g, "a", "b").unwrap();
        let publish = &x[x.find("<publish>").unwrap()..x.find("</publish>").unwrap()];
        assert!(!publish.contains("cmd_vel"));
        assert!(Grants::builtin("/someone/else").is_none());
    }

    #[test]
    fn ros_topics_become_dds_topics_and_bad_ones_are_refused() {
        assert_eq!(dds_topic("/cmd_vel").unwrap(), "rt/cmd_vel");
        assert_eq!(dds_topic("/robot1/*").unwrap(), "rt/robot1/*");
        assert_eq!(dds_topic("*").unwrap(), "*");
        for bad in ["cmd_vel", "/", "/a//b", "/a<b>", "/a b"] {
            assert!(dds_topic(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_governance_is_sros2s_default_for_the_domain() {
        let x = governance_xml(42);
        assert!(x.contains("<id>42</id>"));
        assert!(x.contains(
            "<allow_unauthenticated_participants>false</allow_unauthenticated_participants>"
        ));
        assert!(x.contains("<enable_join_access_control>true</enable_join_access_control>"));
        assert!(x.contains("<metadata_protection_kind>ENCRYPT</metadata_protection_kind>"));
        assert!(x.contains("<data_protection_kind>ENCRYPT</data_protection_kind>"));
        assert!(x.contains("<discovery_protection_kind>ENCRYPT</discovery_protection_kind>"));
    }
}
