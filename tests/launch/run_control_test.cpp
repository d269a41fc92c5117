// DIR/control.json (launch/run_control.hpp): written and read back member by member, and a run
// counts as live only while its launcher process exists and the file is still there (`qvsim fault`
// checks it again just before it publishes, so a run that ended meanwhile is an error, not a fault
// published to nobody); a stale file of a killed launcher is refused by name.
#include "launch/run_control.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../support/shell.hpp"

namespace qvsim::launch {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_run_control_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// The pid of a child that has exited and been reaped: no process has it (until the kernel reuses it).
long pid_of_a_finished_process() {
  const pid_t child = ::fork();
  if (child == 0) {
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

RunControl control_in(const fs::path& dir, long pid) {
  RunControl c;
  c.pid = pid;
  c.out_dir = dir.string();
  c.bus.backend = bus::BackendKind::cyclone;
  c.bus.domain_id = 17;
  c.bus.qos_set = bus::QosSet::lockstep;
  c.bus.interfaces = {"127.0.0.1"};
  c.tick_s = 0.02;
  c.lockstep = true;
  c.fault_readers = 6;
  return c;
}

TEST(RunControl, IsReadBackAsWritten) {
  const fs::path dir = fresh_dir("roundtrip");
  write_run_control(control_in(dir, ::getpid()));
  const RunControl c = read_run_control(dir.string());
  EXPECT_EQ(c.pid, ::getpid());
  EXPECT_EQ(c.out_dir, dir.string());
  EXPECT_EQ(c.bus.backend, bus::BackendKind::cyclone);
  EXPECT_EQ(c.bus.domain_id, 17u);
  EXPECT_EQ(c.bus.qos_set, bus::QosSet::lockstep);
  EXPECT_EQ(c.bus.interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_DOUBLE_EQ(c.tick_s, 0.02);
  EXPECT_EQ(c.fault_readers, 6u);
  EXPECT_FALSE(fs::exists(dir / "control.json.tmp.json"));  // written by rename, never torn
  fs::remove_all(dir);
}

// What `qvsim fault` waits for: the launcher's reader, the four services' listeners (each
// publishes a topic) and the recorder's.
TEST(RunControl, TheRunHasOneFaultReaderPerParticipantThatListens) {
  EXPECT_EQ(run_fault_readers(true), 6u);
  EXPECT_EQ(run_fault_readers(false), 5u);
}

TEST(RunControl, ARunIsLiveOnlyWhileItsLauncherAndItsFileExist) {
  const fs::path dir = fresh_dir("live");
  const RunControl ours = control_in(dir, ::getpid());
  write_run_control(ours);
  EXPECT_TRUE(run_is_live(ours));
  EXPECT_FALSE(run_is_live(control_in(dir, pid_of_a_finished_process())));  // a launcher that died
  fs::remove(dir / kControlFile);  // the launcher removes it when the run ends
  EXPECT_FALSE(run_is_live(ours));
  fs::remove_all(dir);
}

TEST(RunControl, AStaleFileOfAKilledLauncherIsRefusedByName) {
  const fs::path dir = fresh_dir("stale");
  write_run_control(control_in(dir, pid_of_a_finished_process()));
  EXPECT_THROW(read_run_control(dir.string()), std::runtime_error);
  const std::string out = qvsim::testing::output_of("'" + std::string(QVSIM_BINARY) + "' fault --run '" + dir.string() +
                                                    "' pause --target sensors --duration-s 1 2>&1; echo \"rc=$?\"");
  EXPECT_NE(out.find("is not running (a stale file of an interrupted run)"), std::string::npos) << out;
  EXPECT_NE(out.find("rc=1"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace qvsim::launch
