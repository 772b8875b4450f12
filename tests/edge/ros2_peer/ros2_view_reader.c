/* A DDS program built from ROS 2's view of grconv_msgs/GraspArray (CMakeLists.txt beside this file): reads
 * TOPIC on $GRCONV_DDS_DOMAIN for SECONDS with the grasps' QoS (reliable, transient local, keep last 1) and
 * prints "matched_writers=N arrays=M frame_id=..." (the last array's frame_id). Exit 0, or 2 on a DDS error.
 *   grconv-ros2-view-reader TOPIC SECONDS */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>

#include "grconv_grasps.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: grconv-ros2-view-reader TOPIC SECONDS\n");
    return 2;
  }
  const char* env = getenv("GRCONV_DDS_DOMAIN");
  const dds_domainid_t domain = env ? (dds_domainid_t)atoi(env) : DDS_DOMAIN_DEFAULT;
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) return 2;
  const dds_entity_t topic = dds_create_topic(participant, &grconv_msgs_msg_dds__GraspArray__desc, argv[1], NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || reader < 0) return 2;
  const dds_time_t deadline = dds_time() + (dds_duration_t)(atof(argv[2]) * 1e9);
  long arrays = 0;
  uint32_t matched = 0;
  char frame_id[256] = "";
  while (dds_time() < deadline) {
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    const dds_return_t n = dds_take(reader, samples, info, 1, 1);
    if (n < 0) return 2;
    if (n > 0 && info[0].valid_data) {
      const grconv_msgs_msg_dds__GraspArray_* a = samples[0];
      ++arrays;
      snprintf(frame_id, sizeof frame_id, "%s", (const char*)a->header.frame_id); /* char* or char[129] */
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    dds_subscription_matched_status_t status;
    if (dds_get_subscription_matched_status(reader, &status) == 0 && status.current_count > matched)
      matched = status.current_count;
    if (n == 0) dds_sleepfor(DDS_MSECS(10));
  }
  printf("matched_writers=%u arrays=%ld frame_id=%s\n", matched, arrays, frame_id);
  dds_delete(participant);
  return 0;
}
