/* A Cyclone DDS participant (Debian's libddsc with its DDS Security plugins) publishing
 * geometry_msgs/Twist on rt/cmd_vel: the peer of crates/omniservo-cli/tests/security.rs that
 * tells whether Cyclone's DDS Security and RustDDS's agree. Security comes from the Cyclone
 * configuration in CYCLONEDDS_URI, as rmw_cyclonedds would set it from an SROS2 enclave.
 * Usage: secure_peer SECONDS V OMEGA; prints {"sent": N, "matched": M} (M: the most readers
 * matched at once). */
#include <stdio.h>
#include <stdlib.h>
#include "dds/dds.h"
#include "twist.h"

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: secure_peer SECONDS V OMEGA\n");
    return 2;
  }
  const double seconds = atof(argv[1]), v = atof(argv[2]), omega = atof(argv[3]);
  const char *domain_env = getenv("ROS_DOMAIN_ID");
  const dds_domainid_t domain = domain_env ? (dds_domainid_t)atoi(domain_env) : 0;
  dds_entity_t dp = dds_create_participant(domain, NULL, NULL);
  if (dp < 0) {
    fprintf(stderr, "participant: %s\n", dds_strretcode(-dp));
    return 1;
  }
  dds_entity_t topic =
      dds_create_topic(dp, &geometry_msgs_msg_dds__Twist__desc, "rt/cmd_vel", NULL, NULL);
  dds_qos_t *qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_data_representation(qos, 1, (dds_data_representation_id_t[]){DDS_DATA_REPRESENTATION_XCDR1});
  dds_entity_t writer = dds_create_writer(dp, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || writer < 0) {
    fprintf(stderr, "writer: %s\n", dds_strretcode(-(topic < 0 ? topic : writer)));
    dds_delete(dp);
    return 1;
  }
  geometry_msgs_msg_dds__Twist_ twist = {{v, 0.0, 0.0}, {0.0, 0.0, omega}};
  int sent = 0;
  uint32_t matched = 0;
  for (double t = 0.0; t < seconds; t += 0.05) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK &&
        st.current_count > matched)
      matched = st.current_count;
    if (dds_write(writer, &twist) == DDS_RETCODE_OK)
      sent++;
    dds_sleepfor(DDS_MSECS(50));
  }
  printf("{\"sent\": %d, \"matched\": %u}\n", sent, matched);
  dds_delete(dp);
  return 0;
}
