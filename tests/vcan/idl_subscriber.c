/* An independent subscriber built from the IDL alone (issue 11): C, the Cyclone DDS C API and
 * the types idlc generates from host/dds/idl/*.idl - none of plantar's code. It reads
 * every topic plantard publishes (host/dds/README.md: joint states, health, rejections, parameter
 * answers, walking plans, and for both feet the 13 IMUs, the contact estimate, a wrench per pad,
 * the sole deformation and the touchdown plan) until
 * SIGTERM, then writes what it received:
 *   {"rt/plantar/joint_states": {"samples": N, "joints": J}, ...}
 * ("joints": the names in the last JointState_, or the bodies in the last FootContact).
 *
 *   idl_subscriber OUT_JSON
 * The Cyclone DDS configuration comes from CYCLONEDDS_URI (the loopback one in tests). */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "plantar_types.h"
#include "ros2_types.h"

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

struct topic {
  char name[64];
  const dds_topic_descriptor_t* type;
  int reliable; /* the topic's documented QoS (host/dds/README.md): events and state reliable */
  dds_entity_t reader;
  unsigned long samples;
  unsigned long joints; /* JointState_: names in the last sample */
};

static dds_entity_t make_reader(dds_entity_t participant, struct topic* t) {
  dds_qos_t* qos = dds_create_qos();
  /* Volatile, and reliable only where the writer offers it (requested <= offered). */
  dds_qset_reliability(qos, t->reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);
  const dds_entity_t topic = dds_create_topic(participant, t->type, t->name, NULL, NULL);
  const dds_entity_t reader = topic < 0 ? topic : dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return reader;
}

static void take_all(struct topic* t) {
  void* samples[64] = {NULL};
  dds_sample_info_t infos[64];
  for (;;) {
    const dds_return_t n = dds_take(t->reader, samples, infos, 64, 64);
    if (n <= 0) return;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      ++t->samples;
      if (t->type == &sensor_msgs_msg_dds__JointState__desc) {
        t->joints = ((const sensor_msgs_msg_dds__JointState_*)samples[i])->name._length;
      }
      if (t->type == &plantar_msg_FootContact_desc) {
        t->joints = ((const plantar_msg_FootContact*)samples[i])->body._length;
      }
    }
    dds_return_loan(t->reader, samples, n);
    if (n < 64) return;
  }
}

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: idl_subscriber OUT_JSON\n");
    return 2;
  }
  static const char* const kFeet[] = {"left", "right"};
  static const char* const kPads[] = {"heel",      "phalanx_1",  "phalanx_2",
                                      "phalanx_3", "phalanx_4",  "phalanx_5",
                                      "phalanx_6", "metacarpus", "toe_tip"};
  struct topic topics[5 + 2 * (13 + 1 + 9 + 2)];
  size_t count = 0;
  memset(topics, 0, sizeof topics);
#define ADD(type_desc, is_reliable, ...)                                  \
  do {                                                                    \
    snprintf(topics[count].name, sizeof topics[count].name, __VA_ARGS__); \
    topics[count].type = (type_desc);                                     \
    topics[count].reliable = (is_reliable);                               \
    ++count;                                                              \
  } while (0)
  ADD(&sensor_msgs_msg_dds__JointState__desc, 0, "rt/plantar/joint_states");
  ADD(&plantar_msg_NodeHealth_desc, 1, "rt/plantar/health");
  ADD(&plantar_msg_CommandRejection_desc, 1, "rt/plantar/command_rejections");
  ADD(&plantar_msg_ParamResponse_desc, 1, "rt/plantar/param_response");
  ADD(&plantar_msg_WalkingPlan_desc, 0, "rt/plantar/walking_plan");
  for (size_t f = 0; f < 2; ++f) {
    ADD(&plantar_msg_SoleDeformation_desc, 0, "rt/plantar/%s_foot/sole", kFeet[f]);
    ADD(&plantar_msg_ImpactPlan_desc, 0, "rt/plantar/%s_foot/impact_plan", kFeet[f]);
    for (int k = 0; k < 13; ++k) {
      ADD(&sensor_msgs_msg_dds__Imu__desc, 0, "rt/plantar/%s_foot/imu_%02d", kFeet[f], k);
    }
    ADD(&plantar_msg_FootContact_desc, 0, "rt/plantar/%s_foot/contact", kFeet[f]);
    for (size_t p = 0; p < 9; ++p) {
      ADD(&geometry_msgs_msg_dds__WrenchStamped__desc, 0, "rt/plantar/%s_foot/%s/wrench", kFeet[f],
          kPads[p]);
    }
  }
#undef ADD
  const dds_entity_t participant = dds_create_participant(DDS_DOMAIN_DEFAULT, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "idl_subscriber: %s\n", dds_strretcode(participant));
    return 1;
  }
  for (size_t k = 0; k < count; ++k) {
    topics[k].reader = make_reader(participant, &topics[k]);
    if (topics[k].reader < 0) {
      fprintf(stderr, "idl_subscriber: %s: %s\n", topics[k].name, dds_strretcode(topics[k].reader));
      return 1;
    }
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  const struct timespec pause = {0, 20 * 1000 * 1000};
  while (!g_stop) {
    for (size_t k = 0; k < count; ++k) take_all(&topics[k]);
    nanosleep(&pause, NULL);
  }
  for (size_t k = 0; k < count; ++k) take_all(&topics[k]);
  FILE* out = fopen(argv[1], "w");
  if (out == NULL) {
    perror(argv[1]);
    return 1;
  }
  fprintf(out, "{");
  for (size_t k = 0; k < count; ++k) {
    fprintf(out, "%s\"%s\": {\"samples\": %lu, \"joints\": %lu}", k ? ", " : "", topics[k].name,
            topics[k].samples, topics[k].joints);
  }
  fprintf(out, "}\n");
  fclose(out);
  dds_delete(participant);
  return 0;
}
