// report::write_tables on a recording built by hand (tests/support/report_by_hand.hpp): every CSV
// read back as RFC 4180 says and checked cell by cell against the values put in, with the column
// names of report/tables.hpp; an empty recording gives every file with its header only. The enum
// names: every value messages defines (is_known) has one, no two share it, and a value past the
// range reads as its number. fault_parameter for every FaultKind.
#include "report/tables.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/csv.hpp"
#include "../support/report_by_hand.hpp"
#include "../support/temp_dir.hpp"
#include "report/fault_recovery.hpp"

namespace qvsim::report {
namespace {

using report_test::ByHand;
using test_support::CsvTable;
using test_support::read_csv;
using test_support::TempDir;

constexpr double kDeg = 180.0 / std::numbers::pi;

std::vector<std::string> split(const std::string& header) {
  std::vector<std::string> out(1);
  for (const char c : header) {
    if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

// The cells are written with 12 significant digits.
void expect_cell(const CsvTable& t, std::size_t row, const char* column, double expected) {
  EXPECT_NEAR(t.number(row, column), expected, 1e-11 * std::max(1.0, std::abs(expected))) << column << " row " << row;
}

void expect_cells(const CsvTable& t, std::size_t row, const std::vector<std::string>& columns,
                  const Eigen::VectorXd& expected) {
  ASSERT_EQ(columns.size(), static_cast<std::size_t>(expected.size()));
  for (std::size_t i = 0; i < columns.size(); ++i) {
    expect_cell(t, row, columns[i].c_str(), expected[static_cast<Eigen::Index>(i)]);
  }
}

/// Every value from 0 while messages says it is known: a name each, all distinct, none a number;
/// the first value past the range reads as its number.
template <class E, class NameFn>
std::vector<std::string> names_of_range(NameFn name) {
  std::vector<std::string> names;
  std::uint32_t i = 0;
  for (; messages::is_known(static_cast<E>(i)); ++i) {
    const std::string n = name(static_cast<E>(i));
    EXPECT_FALSE(n.empty()) << i;
    EXPECT_NE(n, std::to_string(i)) << "value " << i << " has no name";
    names.push_back(n);
  }
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << "two values share a name";
  EXPECT_EQ(name(static_cast<E>(i)), std::to_string(i));
  EXPECT_EQ(name(static_cast<E>(1000)), "1000");
  return names;
}

TEST(ReportTableNames, EveryEventKindHasItsOwnName) {
  const auto names = names_of_range<messages::EventKind>(event_kind_name);
  EXPECT_EQ(names, (std::vector<std::string>{"info", "mode_change", "fault", "error", "resumed"}));
}

TEST(ReportTableNames, EverySeverityHasItsOwnName) {
  const auto names = names_of_range<messages::Severity>(severity_name);
  EXPECT_EQ(names, (std::vector<std::string>{"info", "warning", "error", "fatal"}));
}

TEST(ReportTableNames, EveryServiceModeHasItsOwnName) {
  const auto names = names_of_range<messages::ServiceMode>(mode_name);
  EXPECT_EQ(names, (std::vector<std::string>{"starting", "running", "degraded", "safe", "stopping", "failed"}));
}

TEST(ReportTableNames, EveryFaultKindHasMessagesName) {
  const auto names = names_of_range<messages::FaultKind>(fault_kind_name);
  ASSERT_EQ(names.size(), 9u);
  for (std::uint32_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(names[i], messages::fault_kind_name(static_cast<messages::FaultKind>(i)));  // one vocabulary
  }
  EXPECT_EQ(report::fault_kind_name(messages::FaultKind::drop), "drop");
  EXPECT_EQ(report::fault_kind_name(messages::FaultKind::partition), "partition");
}

TEST(ReportTableNames, FaultParameterIsTheNumberTheKindReads) {
  using messages::FaultKind;
  messages::FaultCommand c;
  c.probability = 0.25;
  c.delay_s = 0.2;
  c.restart_after_s = 3.0;
  const auto of = [&](FaultKind kind) {
    c.kind = kind;
    return fault_parameter(c);
  };
  for (const FaultKind k : {FaultKind::drop, FaultKind::duplicate, FaultKind::reorder, FaultKind::loss}) {
    EXPECT_EQ(of(k), "p = 0.25") << messages::fault_kind_name(k);
  }
  EXPECT_EQ(of(FaultKind::delay), "0.2 s");
  EXPECT_EQ(of(FaultKind::kill), "restart after 3 s");
  c.restart_after_s = 0.0;
  EXPECT_EQ(of(FaultKind::kill), "restart by policy");
  for (const FaultKind k : {FaultKind::clear, FaultKind::pause, FaultKind::partition, static_cast<FaultKind>(99)}) {
    EXPECT_EQ(of(k), "") << static_cast<std::uint32_t>(k);
  }
}

class ReportTables : public ::testing::Test {
 protected:
  void SetUp() override { write_tables(dir_.path(), data_.recording, data_.series); }
  CsvTable table(const char* name) const { return read_csv(dir_ / name); }
  const Recording& r() const { return data_.recording; }

  TempDir dir_{"qvsim_report_tables"};
  ByHand data_;
};

TEST_F(ReportTables, TruthRowsAreTheStatesWithTheirDrifts) {
  const CsvTable t = table("truth.csv");
  EXPECT_EQ(t.header, split("tick,t_s,qx,qy,qz,qw,wx,wy,wz,hx,hy,hz,energy_J,HNx,HNy,HNz,H_norm,energy_drift,"
                            "momentum_drift,pointing_deg"));
  ASSERT_EQ(t.rows.size(), 3u);
  const double pointing[] = {0.3, 0.2, 0.1};
  for (std::size_t k = 0; k < 3; ++k) {
    const double kd = static_cast<double>(k);
    EXPECT_EQ(t.at(k, "tick"), std::to_string(k));
    expect_cell(t, k, "t_s", 0.1 * kd);
    // A rotation of 0.1 k about z: (0, 0, sin(0.05 k), cos(0.05 k)), scalar last.
    expect_cells(t, k, {"qx", "qy", "qz", "qw"}, Eigen::Vector4d(0.0, 0.0, std::sin(0.05 * kd), std::cos(0.05 * kd)));
    expect_cells(t, k, {"wx", "wy", "wz"}, Eigen::Vector3d(0.0, 0.0, 1.0));
    expect_cells(t, k, {"hx", "hy", "hz"}, 0.01 * kd * Eigen::Vector3d(1.0, 2.0, 3.0));
    expect_cell(t, k, "energy_J", 1.5 + 0.1 * kd);
    expect_cells(t, k, {"HNx", "HNy", "HNz"}, Eigen::Vector3d(0.001 * kd, 0.0, 3.0));
    expect_cell(t, k, "H_norm", std::sqrt(1e-6 * kd * kd + 9.0));
    expect_cell(t, k, "energy_drift", 0.1 * kd / 1.5);
    expect_cell(t, k, "momentum_drift", 0.001 * kd / 3.0);
    expect_cell(t, k, "pointing_deg", pointing[k] * kDeg);
  }
}

TEST_F(ReportTables, EstimateRows) {
  const CsvTable t = table("estimate.csv");
  EXPECT_EQ(t.header, split("tick,t_s,qx,qy,qz,qw,wx,wy,wz,bx,by,bz,is_prediction,last_nis,nis_dof"));
  ASSERT_EQ(t.rows.size(), 2u);
  for (std::size_t row = 0; row < 2; ++row) {
    const std::uint64_t k = row == 0 ? 0 : 2;
    const double kd = static_cast<double>(k);
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())) * ByHand::truth_q(k);
    EXPECT_EQ(t.at(row, "tick"), std::to_string(k));
    expect_cell(t, row, "t_s", 0.1 * kd);
    expect_cells(t, row, {"qx", "qy", "qz", "qw"}, Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()));
    expect_cells(t, row, {"wx", "wy", "wz"}, Eigen::Vector3d(1e-3 * kd, 0.0, 1.0));
    expect_cells(t, row, {"bx", "by", "bz"}, Eigen::Vector3d(1e-5, -2e-5, 3e-5 * kd));
    EXPECT_EQ(t.at(row, "is_prediction"), k == 2 ? "1" : "0");
    expect_cell(t, row, "last_nis", 2.5 + kd);
    EXPECT_EQ(t.at(row, "nis_dof"), "3");
  }
}

TEST_F(ReportTables, AttitudeErrorInDegreesWithNanForAnUnknownSigma) {
  const CsvTable t = table("attitude_error.csv");
  EXPECT_EQ(t.header, split("tick,t_s,ex_deg,ey_deg,ez_deg,s3x_deg,s3y_deg,s3z_deg,angle_deg"));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.at(0, "tick"), "0");
  expect_cells(t, 0, {"ex_deg", "ey_deg", "ez_deg"}, Eigen::Vector3d(0.006, 0.008, 0.0) * kDeg);
  expect_cells(t, 0, {"s3x_deg", "s3y_deg", "s3z_deg"}, Eigen::Vector3d::Constant(0.03 * kDeg));
  expect_cell(t, 0, "angle_deg", 0.01 * kDeg);
  EXPECT_EQ(t.at(1, "tick"), "2");
  expect_cell(t, 1, "t_s", 0.2);
  expect_cell(t, 1, "ez_deg", -0.02 * kDeg);
  EXPECT_EQ(t.at(1, "s3x_deg"), "nan");
  expect_cells(t, 1, {"s3y_deg", "s3z_deg"}, Eigen::Vector2d(0.03, 0.01) * kDeg);
  expect_cell(t, 1, "angle_deg", 0.02 * kDeg);
}

TEST_F(ReportTables, CommandsHaveAColumnPerWheelOfTheWidestCommand) {
  const CsvTable t = table("commands.csv");
  EXPECT_EQ(t.header, split("tick,apply_tick,t_s,tau_x,tau_y,tau_z,wheel_1,wheel_2,wheel_3"));
  ASSERT_EQ(t.rows.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(t.at(k, "tick"), std::to_string(k));
    EXPECT_EQ(t.at(k, "apply_tick"), std::to_string(k + 1));
    expect_cells(t, k, {"tau_x", "tau_y", "tau_z"}, static_cast<double>(k + 1) * Eigen::Vector3d(0.1, -0.2, 0.3));
  }
  expect_cells(t, 0, {"wheel_1", "wheel_2"}, Eigen::Vector2d(0.01, 0.02));
  EXPECT_EQ(t.at(0, "wheel_3"), "nan");  // a command of two wheels
  expect_cells(t, 1, {"wheel_1", "wheel_2", "wheel_3"}, Eigen::Vector3d(0.03, 0.04, 0.05));
}

TEST_F(ReportTables, ResidualRowsWithTheirNorm) {
  const CsvTable t = table("residuals.csv");
  EXPECT_EQ(t.header, split("tick,t_s,sensor_id,rx,ry,rz,norm,sigma"));
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.at(0, "sensor_id"), "1");
  expect_cell(t, 0, "norm", 1e-3);
  expect_cell(t, 0, "sigma", 0.002);
  EXPECT_EQ(t.at(1, "sensor_id"), "2");
  expect_cells(t, 1, {"rx", "ry", "rz", "norm"}, Eigen::Vector4d(3e-3, -4e-3, 0.0, 5e-3));
  EXPECT_EQ(t.at(2, "tick"), "2");
  expect_cells(t, 2, {"t_s", "rz", "norm", "sigma"}, Eigen::Vector4d(0.2, 5e-3, 5e-3, 0.01));
}

TEST_F(ReportTables, LatencyOfEveryMessageOfEveryChannelInChannelOrder) {
  const CsvTable t = table("latency.csv");
  EXPECT_EQ(t.header, split("topic,latency_ms"));
  ASSERT_EQ(t.rows.size(), 6u);
  const std::vector<std::string> topics = {"qvsim/state",    "qvsim/state",    "qvsim/state",
                                           "qvsim/estimate", "qvsim/estimate", "other,\"telemetry\""};
  for (std::size_t i = 0; i < topics.size(); ++i) {
    EXPECT_EQ(t.at(i, "topic"), topics[i]);
    expect_cell(t, i, "latency_ms", i == 5 ? 0.25 : 1.0);
  }
}

TEST_F(ReportTables, EventsOfEverySeverityAndKindWithModesOnlyForAModeChange) {
  const CsvTable t = table("events.csv");
  EXPECT_EQ(t.header, split("t_s,tick,source,kind,severity,code,old_mode,new_mode,text"));
  ASSERT_EQ(t.rows.size(), r().events.size());
  std::set<std::string> severities;
  std::set<std::string> kinds;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const messages::Event& e = r().events[i].sample;
    expect_cell(t, i, "t_s", e.header.sim_time_s);
    EXPECT_EQ(t.at(i, "tick"), std::to_string(e.header.tick));
    EXPECT_EQ(t.at(i, "source"), e.header.source);
    EXPECT_EQ(t.at(i, "code"), std::to_string(e.code));
    EXPECT_EQ(t.at(i, "text"), e.text);  // quoted where it holds a comma, a quote or a line break
    severities.insert(t.at(i, "severity"));
    kinds.insert(t.at(i, "kind"));
    if (i != 0) {
      EXPECT_EQ(t.at(i, "old_mode"), "") << i;
      EXPECT_EQ(t.at(i, "new_mode"), "") << i;
    }
  }
  EXPECT_EQ(t.at(0, "kind"), "mode_change");
  EXPECT_EQ(t.at(0, "old_mode"), "starting");
  EXPECT_EQ(t.at(0, "new_mode"), "running");
  EXPECT_EQ(t.at(1, "text"), "NIS high, \"3 sigma\"\nsecond line");
  EXPECT_EQ(t.at(1, "severity"), "warning");
  EXPECT_EQ(t.at(6, "severity"), "fatal");
  EXPECT_EQ(severities, (std::set<std::string>{"info", "warning", "error", "fatal"}));
  EXPECT_EQ(kinds, (std::set<std::string>{"info", "mode_change", "fault", "error", "resumed"}));
}

TEST_F(ReportTables, AFaultOfEachKindWithTheFieldsItReads) {
  const CsvTable t = table("faults.csv");
  EXPECT_EQ(t.header, split("t_s,tick,source,fault_id,target,topic,peer,kind,probability,delay_s,restart_after_s,"
                            "start_tick,duration_ticks"));
  ASSERT_EQ(t.rows.size(), 9u);
  const std::vector<std::string> kinds = {"clear", "drop",  "delay", "duplicate", "reorder",
                                          "kill",  "pause", "loss",  "partition"};
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    EXPECT_EQ(t.at(i, "kind"), kinds[i]);
    EXPECT_EQ(t.at(i, "fault_id"), std::to_string(10 + i));
    EXPECT_EQ(t.at(i, "source"), "operator");
    EXPECT_EQ(t.at(i, "tick"), "1");
    EXPECT_EQ(t.at(i, "target"), "sensors");
    const bool on_topic = i <= 4;  // clear and the four topic faults
    EXPECT_EQ(t.at(i, "topic"), on_topic ? "qvsim/measurement/vector" : "") << kinds[i];
    EXPECT_EQ(t.at(i, "peer"), kinds[i] == "loss" ? "controller" : "") << kinds[i];
    const bool reads_p = kinds[i] == "drop" || kinds[i] == "duplicate" || kinds[i] == "reorder" || kinds[i] == "loss";
    expect_cell(t, i, "probability", reads_p ? 0.25 : 0.0);
    expect_cell(t, i, "delay_s", kinds[i] == "delay" ? 0.2 : 0.0);
    expect_cell(t, i, "restart_after_s", kinds[i] == "kill" ? 3.0 : 0.0);
    EXPECT_EQ(t.at(i, "start_tick"), std::to_string(100 + i));
    EXPECT_EQ(t.at(i, "duration_ticks"), "50");
  }
}

// The kill of the estimator between its estimates of ticks 0 and 2 (report_by_hand.hpp): its one
// stream, qvsim/estimate, silent from the receipt of tick 0's estimate to tick 2's (200 ms), back
// 20 ms after the injection; the skipped kill has one row without a stream.
TEST_F(ReportTables, FaultRecoveryRowsPerStreamOfTheTarget) {
  const CsvTable t = table("fault_recovery.csv");
  EXPECT_EQ(t.header,
            split("fault,kind,target,skipped,injected_tick,injected_sim_s,back_after_s,back_sim_s,"
                  "streams_back_after_s,recovered_after_s,launcher_recovered_after_s,topic,last_tick,last_sim_s,"
                  "first_tick,first_sim_s,silent_s,sim_gap_s,resumed_after_s,step_sim_s"));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.at(0, "fault"), "crash");
  EXPECT_EQ(t.at(0, "kind"), "kill");
  EXPECT_EQ(t.at(0, "target"), "estimator");
  EXPECT_EQ(t.at(0, "skipped"), "");
  EXPECT_EQ(t.at(0, "injected_tick"), "1");
  expect_cell(t, 0, "back_after_s", 0.020);
  EXPECT_EQ(t.at(0, "topic"), "qvsim/estimate");
  EXPECT_EQ(t.at(0, "last_tick"), "0");
  EXPECT_EQ(t.at(0, "first_tick"), "2");
  expect_cells(t, 0, {"last_sim_s", "first_sim_s", "silent_s", "sim_gap_s"}, Eigen::Vector4d(0.0, 0.2, 0.2, 0.2));
  expect_cell(t, 0, "resumed_after_s", 0.203 - 0.150);  // receipt of tick 2's estimate − injection
  EXPECT_EQ(t.at(0, "launcher_recovered_after_s"), "nan");  // the launcher said nothing

  EXPECT_EQ(t.at(1, "fault"), "late");
  EXPECT_EQ(t.at(1, "target"), "sensors");
  EXPECT_EQ(t.at(1, "skipped"), "not running");
  for (const char* empty : {"topic", "last_tick", "last_sim_s", "first_tick", "first_sim_s"}) {
    EXPECT_EQ(t.at(1, empty), "") << empty;
  }
  for (const char* nan : {"back_after_s", "silent_s", "sim_gap_s", "resumed_after_s", "step_sim_s"}) {
    EXPECT_EQ(t.at(1, nan), "nan") << nan;
  }
}

TEST(ReportTablesEmpty, AnEmptyRecordingGivesEveryFileWithItsHeaderOnly) {
  const TempDir dir("qvsim_report_tables_empty");
  write_tables(dir.path(), Recording{}, Series{});
  for (const char* name : {"truth.csv", "estimate.csv", "attitude_error.csv", "commands.csv", "residuals.csv",
                           "latency.csv", "events.csv", "faults.csv", "fault_recovery.csv"}) {
    const CsvTable t = read_csv(dir / name);
    EXPECT_FALSE(t.header.empty()) << name;
    EXPECT_TRUE(t.rows.empty()) << name;
  }
  EXPECT_EQ(read_csv(dir / "commands.csv").header, split("tick,apply_tick,t_s,tau_x,tau_y,tau_z"));  // no wheels
}

TEST(ReportTablesEmpty, AnUnwritableDirectoryIsAnErrorNamingTheFile) {
  const TempDir dir("qvsim_report_tables_missing");
  try {
    write_tables(dir / "does_not_exist", Recording{}, Series{});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist/truth.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qvsim::report
