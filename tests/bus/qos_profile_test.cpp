// The shipped QoS table says what the issue asks of each topic, in both sets, and the reader of
// the file rejects every malformed entry naming file, line and key.
#include "bus/qos_profile.hpp"

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/yaml_config.hpp"

namespace qvsim::bus {
namespace {

using namespace std::chrono_literals;

std::string shipped_file() { return std::string(QVSIM_SOURCE_DIR) + "/deploy/qos/qvsim_qos.yaml"; }

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(QosProfile, TheCompiledInCopyIsTheShippedFile) {
  EXPECT_EQ(std::string(built_in_qos_yaml()), read(shipped_file()));
}

TEST(QosProfile, RealtimeSetMatchesTheTopicTable) {
  const QosProfile p = QosProfile::load_file(shipped_file(), QosSet::realtime);
  for (const TopicId t : {TopicId::state, TopicId::vector_measurement, TopicId::gyro_measurement}) {
    EXPECT_EQ(p[t].reliability, Reliability::best_effort) << topic_name(t);
    EXPECT_EQ(p[t].history, History::keep_last) << topic_name(t);
  }
  EXPECT_EQ(p[TopicId::state].depth, 1);
  EXPECT_EQ(p[TopicId::command].reliability, Reliability::reliable);
  EXPECT_EQ(p[TopicId::command].history, History::keep_all);
  EXPECT_TRUE(p[TopicId::command].deadline.has_value());
  EXPECT_TRUE(p[TopicId::estimate].deadline.has_value());
  EXPECT_EQ(p[TopicId::estimate].reliability, Reliability::reliable);
  EXPECT_TRUE(p[TopicId::status].liveliness_lease.has_value());
  EXPECT_EQ(p[TopicId::status].durability, Durability::transient_local);
  for (const TopicId t : {TopicId::event, TopicId::fault}) {
    EXPECT_EQ(p[t].reliability, Reliability::reliable) << topic_name(t);
    EXPECT_EQ(p[t].history, History::keep_all) << topic_name(t);
  }
}

TEST(QosProfile, LockstepMakesEverythingTheBarrierWaitsForReliableAndKeepAll) {
  const QosProfile realtime = QosProfile::built_in(QosSet::realtime);
  const QosProfile lockstep = QosProfile::built_in(QosSet::lockstep);
  EXPECT_EQ(lockstep.set, QosSet::lockstep);
  for (const TopicId t :
       {TopicId::state, TopicId::vector_measurement, TopicId::gyro_measurement, TopicId::command, TopicId::estimate}) {
    EXPECT_EQ(lockstep[t].reliability, Reliability::reliable) << topic_name(t);
    EXPECT_EQ(lockstep[t].history, History::keep_all) << topic_name(t);
    // "Matched" is one-sided: a reader that matches after the first sample must still get it.
    EXPECT_EQ(lockstep[t].durability, Durability::transient_local) << topic_name(t);
  }
  // The rest is the same in both sets.
  for (const TopicId t : {TopicId::status, TopicId::event, TopicId::fault}) {
    EXPECT_EQ(lockstep[t].reliability, realtime[t].reliability);
    EXPECT_EQ(lockstep[t].history, realtime[t].history);
    EXPECT_EQ(lockstep[t].capacity(), realtime[t].capacity());
    EXPECT_EQ(lockstep[t].durability, realtime[t].durability);
    EXPECT_EQ(lockstep[t].liveliness_lease, realtime[t].liveliness_lease);
  }
}

std::string minimal(const std::string& state_entry) {
  std::string text = "version: 1\nsets:\n  realtime:\n    qvsim/state: " + state_entry + "\n";
  for (const char* topic : {"qvsim/measurement/vector", "qvsim/measurement/gyro", "qvsim/command", "qvsim/estimate",
                            "qvsim/status", "qvsim/event", "qvsim/fault"}) {
    text +=
        std::string("    ") + topic + ": {reliability: reliable, history: keep_last, depth: 2, durability: volatile}\n";
  }
  return text;
}

TEST(QosProfile, ParsesEveryKey) {
  const QosProfile p = QosProfile::parse(
      minimal("{reliability: reliable, history: keep_all, max_samples: 7, durability: transient_local, "
              "deadline_ms: 20, liveliness_lease_ms: 300}"),
      "test.yaml", QosSet::realtime);
  const TopicQos& s = p[TopicId::state];
  EXPECT_EQ(s.reliability, Reliability::reliable);
  EXPECT_EQ(s.history, History::keep_all);
  EXPECT_EQ(s.max_samples, 7);
  EXPECT_EQ(s.capacity(), 7);
  EXPECT_EQ(s.durability, Durability::transient_local);
  EXPECT_EQ(s.deadline, 20ms);
  EXPECT_EQ(s.liveliness_lease, 300ms);
  EXPECT_EQ(p[TopicId::event].depth, 2);
  EXPECT_FALSE(p[TopicId::event].deadline.has_value());
  EXPECT_EQ(p.source, "test.yaml");
}

void expect_error(const std::string& text, const std::string& where, QosSet set = QosSet::realtime) {
  try {
    QosProfile::parse(text, "q.yaml", set);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
  }
}

TEST(QosProfile, RejectsMalformedEntriesNamingTheKey) {
  const std::string ok = "{reliability: reliable, history: keep_last, depth: 1, durability: volatile}";
  expect_error(minimal("{reliability: sometimes, history: keep_last, depth: 1, durability: volatile}"),
               "q.yaml:4: key 'sets.realtime.qvsim/state.reliability'");
  expect_error(minimal("{reliability: reliable, history: keep_last, depth: 0, durability: volatile}"), "depth");
  expect_error(minimal("{reliability: reliable, history: keep_last, depth: 20000, durability: volatile}"), "depth");
  expect_error(minimal("{reliability: reliable, history: keep_all, depth: 3, max_samples: 3, durability: volatile}"),
               "depth");
  expect_error(minimal("{reliability: reliable, history: keep_last, depth: 1, max_samples: 3, durability: volatile}"),
               "max_samples");
  expect_error(minimal("{reliability: reliable, history: keep_last, depth: 1, durability: volatile, deadline_ms: 0}"),
               "deadline_ms");
  expect_error(minimal("{reliability: reliable, history: keep_last, depth: 1, durability: volatile, colour: red}"),
               "colour");
  expect_error(minimal("{reliability: reliable, history: keep_last, depth: 1}"), "durability");
  std::string v2 = minimal(ok);
  v2.replace(v2.find("version: 1"), 10, "version: 2");
  expect_error(v2, "version");
  std::string missing = minimal(ok);
  missing.erase(missing.find("    qvsim/fault"));
  expect_error(missing, "qvsim/fault");
  expect_error(minimal(ok) + "    qvsim/extra: " + ok + "\n", "qvsim/extra");
  expect_error(minimal(ok), "lockstep", QosSet::lockstep);  // the set is missing
}

}  // namespace
}  // namespace qvsim::bus
