// DDS Security on both vendors (bus/security.hpp, bus/keystore.hpp, docs/dds.md "Security"), with
// one keystore made per test binary by the real keystore code (openssl underneath):
//   - the keystore: files and modes, documents that openssl itself verifies against the CA, the
//     subject of every certificate in the exact RFC 2253 form, refusals of `add`;
//   - a secure writer and reader (two processes, two identities) exchange commands, while an
//     intruder without security on the same domain neither hears the secure writer nor gets its
//     own commands into the secure reader (the secure writer never even matches it);
//   - every identity can create exactly the endpoints its service's code creates (listed here
//     from services/*, independently of the grant table), and the vendor refuses every endpoint
//     the grant does not name — e.g. the sensors identity cannot make a command writer;
//   - missing keystore files are named before the vendor sees them, as are domains the keystore's
//     documents cannot cover; inproc refuses security.
// Cyclone configures security per domain and a process holds one domain object per id, so the
// second identity of a pair and the intruder run as child processes: this binary re-executed with
// --gtest_filter=DdsSecurityChild.* and the role in QVSIM_SECURITY_CHILD.
// Domains 100-103 (each test its own); participants on loopback only (the BusConfig default).
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "bus/bus.hpp"
#include "bus/keystore.hpp"
#include "bus/security.hpp"
#include "../support/shell.hpp"
#include "support/dds_fixture.hpp"
#include "support/samples.hpp"

extern char** environ;

namespace qvsim::bus {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using messages::ActuatorCommand;

constexpr const char* kChildVariable = "QVSIM_SECURITY_CHILD";

/// The keystore of this test binary, made on first use, removed at exit (by the parent only).
class TestKeystore final {
 public:
  static const fs::path& dir() {
    static TestKeystore keystore;
    return keystore.dir_;
  }
  ~TestKeystore() {
    if (owner_) {
      std::error_code ec;
      fs::remove_all(dir_, ec);
    }
  }

 private:
  TestKeystore() {
    if (const char* inherited = std::getenv("QVSIM_SECURITY_KEYSTORE")) {
      dir_ = inherited;
      return;
    }
    dir_ = fs::temp_directory_path() / ("qvsim_dds_security_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    init_keystore(dir_);
    owner_ = true;
  }
  fs::path dir_;
  bool owner_ = false;
};

BusConfig secure_config(BackendKind backend, std::uint32_t domain, const std::string& identity) {
  BusConfig config = testing::dds_config(backend, domain, identity);
  config.security = SecurityConfig{TestKeystore::dir().string(), identity};
  return config;
}

using qvsim::testing::read_text;
using qvsim::testing::sh;

// --- child processes -----------------------------------------------------------------------

/// What a child does: role "reader" takes commands and counts them by source; "intruder" (no
/// security) does the same and also writes commands of its own every 20 ms. Both stop 1 s after
/// the parent creates `done`, or after 40 s, and write "source count" lines to `out`.
struct ChildSpec final {
  std::string role;
  BackendKind backend = BackendKind::fastdds;
  std::uint32_t domain = 0;
  std::string identity;  ///< empty: no security
  fs::path done;
  fs::path out;

  std::string encode() const {
    return role + ";" + std::string(backend_name(backend)) + ";" + std::to_string(domain) + ";" + identity + ";" +
           done.string() + ";" + out.string();
  }
  static ChildSpec decode(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    std::string part;
    while (std::getline(in, part, ';')) {
      parts.push_back(part);
    }
    parts.resize(6);
    return ChildSpec{parts[0], backend_from_name(parts[1]).value_or(BackendKind::fastdds),
                     static_cast<std::uint32_t>(std::stoul(parts[2])), parts[3], parts[4], parts[5]};
  }
};

class Child final {
 public:
  explicit Child(const ChildSpec& spec) {
    std::vector<std::string> env_text{std::string(kChildVariable) + "=" + spec.encode(),
                                      "QVSIM_SECURITY_KEYSTORE=" + TestKeystore::dir().string()};
    for (char** e = environ; *e != nullptr; ++e) {
      env_text.emplace_back(*e);
    }
    std::vector<std::string> arg_text{"/proc/self/exe", "--gtest_filter=DdsSecurityChild.Role"};
    std::vector<char*> argv, envp;
    for (std::string& a : arg_text) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    for (std::string& e : env_text) {
      envp.push_back(e.data());
    }
    envp.push_back(nullptr);
    const std::string exe = fs::read_symlink("/proc/self/exe").string();
    if (posix_spawn(&pid_, exe.c_str(), nullptr, nullptr, argv.data(), envp.data()) != 0) {
      pid_ = -1;
    }
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// The exit code (-1 if it could not be started or was killed).
  int wait() {
    if (pid_ <= 0) {
      return -1;
    }
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
};

std::map<std::string, int> read_counts(const fs::path& path) {
  std::map<std::string, int> counts;
  std::ifstream in(path);
  std::string source;
  int n = 0;
  while (in >> source >> n) {
    counts[source] = n;
  }
  return counts;
}

void run_child(const ChildSpec& spec) {
  BusConfig config = testing::dds_config(spec.backend, spec.domain, spec.identity.empty() ? "intruder" : spec.identity);
  if (!spec.identity.empty()) {
    config.security = SecurityConfig{TestKeystore::dir().string(), spec.identity};
  }
  const Bus bus(config);
  Reader<ActuatorCommand> in = bus.reader<ActuatorCommand>();
  std::optional<Writer<ActuatorCommand>> out;
  if (spec.role == "intruder") {
    out.emplace(bus.writer<ActuatorCommand>());
  }
  std::map<std::string, int> counts;
  const auto give_up = std::chrono::steady_clock::now() + 40s;
  std::optional<std::chrono::steady_clock::time_point> end;
  std::uint64_t tick = 0;
  while (std::chrono::steady_clock::now() < (end ? *end : give_up)) {
    if (!end && fs::exists(spec.done)) {
      end = std::chrono::steady_clock::now() + 1s;
    }
    if (out) {
      ActuatorCommand c = testing::valid_sample<ActuatorCommand>(7);
      c.header.tick = ++tick;
      out->write(c);
    }
    if (in.wait(20ms)) {
      for (const ActuatorCommand& c : in.take()) {
        ++counts[c.header.source];
      }
    }
  }
  std::ofstream file(spec.out);
  for (const auto& [source, n] : counts) {
    file << source << " " << n << "\n";
  }
}

TEST(DdsSecurityChild, Role) {
  const char* spec = std::getenv(kChildVariable);
  if (spec == nullptr) {
    GTEST_SKIP() << "runs only as a child process of the other tests";
  }
  run_child(ChildSpec::decode(spec));
}

// --- the keystore ----------------------------------------------------------------------------

TEST(DdsSecurityKeystore, HoldsEveryIdentityWithVerifiableDocumentsAndPrivateKeys) {
  const fs::path& dir = TestKeystore::dir();
  const std::string ca = (dir / "ca" / "cert.pem").string();
  EXPECT_EQ(fs::status(dir / "ca" / "key.pem").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(sh("openssl smime -verify -in '" + (dir / "governance.p7s").string() + "' -CAfile '" + ca +
                "' -text -out /dev/null 2>/dev/null"),
            0);
  for (const char* name : {"dynamics", "sensors", "estimator", "controller", "recorder", "monitor", "operator"}) {
    SCOPED_TRACE(name);
    const fs::path mine = dir / name;
    EXPECT_EQ(fs::status(mine / "key.pem").permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write);
    EXPECT_EQ(sh("openssl verify -CAfile '" + ca + "' '" + (mine / "cert.pem").string() + "' >/dev/null 2>&1"), 0);
    const fs::path subject = mine.parent_path() / (std::string(name) + ".subject.txt");
    ASSERT_EQ(sh("openssl x509 -in '" + (mine / "cert.pem").string() + "' -noout -subject -nameopt RFC2253 > '" +
                  subject.string() + "'"),
              0);
    EXPECT_EQ(read_text(subject), "subject=CN=" + std::string(name) + ",O=qvsim,C=XX\n");
    fs::remove(subject);
    const fs::path text = mine.parent_path() / (std::string(name) + ".permissions.xml");
    ASSERT_EQ(sh("openssl smime -verify -in '" + (mine / "permissions.p7s").string() + "' -CAfile '" + ca +
                  "' -text -out '" + text.string() + "' 2>/dev/null"),
              0);
    const std::string xml = read_text(text);
    fs::remove(text);
    EXPECT_NE(xml.find("<subject_name>CN=" + std::string(name) + ",O=qvsim,C=XX</subject_name>"), std::string::npos);
    EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos);
  }
}

TEST(DdsSecurityKeystore, AddMakesOneMoreIdentityAndRefusesBadRequests) {
  const fs::path& dir = TestKeystore::dir();
  add_identity(dir, "operator-2", "operator");
  EXPECT_TRUE(fs::is_regular_file(dir / "operator-2" / "permissions.p7s"));
  EXPECT_THROW(add_identity(dir, "operator-2", "operator"), KeystoreError);  // exists
  EXPECT_THROW(add_identity(dir, "pilot", "pilot"), KeystoreError);          // no such role
  EXPECT_THROW(add_identity(dir, "Bad Name", "operator"), KeystoreError);
  EXPECT_THROW(add_identity(dir, "x;rm -rf", "operator"), KeystoreError);
  EXPECT_THROW(init_keystore(dir), KeystoreError);  // never overwritten
  EXPECT_THROW(add_identity(dir / "nowhere", "operator-3", "operator"), KeystoreError);
}

TEST(DdsSecurityConfig, MissingFilesAreNamedAndInprocRefusesSecurity) {
  const fs::path copy = fs::temp_directory_path() / ("qvsim_dds_security_copy_" + std::to_string(::getpid()));
  fs::remove_all(copy);
  fs::copy(TestKeystore::dir(), copy, fs::copy_options::recursive);
  fs::remove(copy / "sensors" / "permissions.p7s");
  fs::remove(copy / "governance.p7s");
  for (const BackendKind backend : {BackendKind::fastdds, BackendKind::cyclone}) {
    SCOPED_TRACE(backend_name(backend));
    BusConfig config = testing::dds_config(backend, 100, "sensors");
    config.security = SecurityConfig{copy.string(), "sensors"};
    try {
      const Bus bus(config);
      ADD_FAILURE() << "a bus without governance was made";
    } catch (const BusError& e) {
      EXPECT_NE(std::string(e.what()).find((copy / "governance.p7s").string()), std::string::npos) << e.what();
    }
    config.security->identity = "nobody";
    EXPECT_THROW(Bus{config}, BusError);
    BusConfig high = secure_config(backend, kMaxSecureDomainId + 1, "sensors");  // Cyclone's parsers stop at 230
    EXPECT_THROW(Bus{high}, BusError);
  }
  fs::remove_all(copy);
  BusConfig inproc;
  inproc.security = SecurityConfig{TestKeystore::dir().string(), "sensors"};
  EXPECT_THROW(Bus{inproc}, BusError);
}

// --- secure exchange and the intruder --------------------------------------------------------

class DdsSecurity : public ::testing::TestWithParam<BackendKind> {};

/// The secure writer's view of its peers: the secure reader ("dynamics") discovered and
/// authorized, after it was discovered; the open intruder never authorized.
void expect_reader_authorized_and_intruder_not(const std::vector<PeerReport>& peers) {
  const std::string described = describe_peers(peers);
  const auto named = [&](const std::string& name) -> const PeerReport* {
    for (const PeerReport& p : peers) {
      if (p.name == name) {
        return &p;
      }
    }
    return nullptr;
  };
  const PeerReport* reader = named("dynamics");
  ASSERT_NE(reader, nullptr) << "the secure reader's participant is not among the peers: " << described;
  EXPECT_EQ(reader->authentication, Authentication::authorized) << described;
  EXPECT_GE(reader->authenticated_s, reader->discovered_s) << described;
  if (const PeerReport* intruder = named("intruder")) {
    EXPECT_NE(intruder->authentication, Authentication::authorized) << described;
  }
}

TEST_P(DdsSecurity, SecurePairExchangesCommandsAndAnIntruderGetsNothingIn) {
  const BackendKind backend = GetParam();
  const std::uint32_t domain = backend == BackendKind::fastdds ? 100 : 101;
  const fs::path tmp = fs::temp_directory_path() /
                       ("qvsim_dds_security_run_" + std::to_string(::getpid()) + std::string(backend_name(backend)));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const fs::path done = tmp / "done";
  Child reader(ChildSpec{"reader", backend, domain, "dynamics", done, tmp / "reader.txt"});
  Child intruder(ChildSpec{"intruder", backend, domain, "", done, tmp / "intruder.txt"});

  const auto start = std::chrono::steady_clock::now();
  const Bus bus(secure_config(backend, domain, "controller"));
  Writer<ActuatorCommand> out = bus.writer<ActuatorCommand>();
  ASSERT_TRUE(out.wait_for_readers(1, 20s)) << "the secure reader never matched";
  const double match_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  constexpr int kCommands = 50;
  for (int i = 1; i <= kCommands; ++i) {
    ActuatorCommand c = testing::valid_sample<ActuatorCommand>(3);
    c.header.tick = static_cast<std::uint64_t>(i);
    ASSERT_TRUE(out.write(c));
    std::this_thread::sleep_for(20ms);
  }
  // The intruder has been writing all along; give the secure reader a moment more, then stop.
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(out.stats().matched_readers, 1u) << "the secure writer matched the intruder's reader";
  std::ofstream(done) << "done\n";
  EXPECT_EQ(reader.wait(), 0);
  EXPECT_EQ(intruder.wait(), 0);

  const std::map<std::string, int> secure = read_counts(tmp / "reader.txt");
  const std::map<std::string, int> open = read_counts(tmp / "intruder.txt");
  EXPECT_EQ(secure.count("controller") ? secure.at("controller") : 0, kCommands);
  EXPECT_EQ(secure.count("intruder"), 0u) << "an unauthenticated participant's command got in";
  EXPECT_EQ(open.count("controller"), 0u) << "the intruder read the secure writer's commands";
  EXPECT_GT(open.count("intruder") ? open.at("intruder") : 0, 0) << "the intruder did not run (its own samples)";
  if (backend == BackendKind::fastdds) {  // Fast DDS reports its peers' handshakes (bus/peer_report.hpp)
    expect_reader_authorized_and_intruder_not(bus.peers());
  }
  std::printf("[measured] %s: secure writer matched the secure reader %.2f s after its participant was made\n",
              std::string(backend_name(backend)).c_str(), match_s);
  fs::remove_all(tmp);
}

// --- least privilege --------------------------------------------------------------------------

/// The endpoints each participant's code creates (services/*/, services/common/fault_listener.cpp,
/// launch/run_monitor.cpp, fault_supervisor.cpp, fault_command.cpp), written out here rather
/// than taken from the grant table. Controller: state or estimate, by scenario; both are listed.
/// The recorder reads raw.
struct ServiceEndpoints final {
  const char* identity;
  std::set<TopicId> writers;
  std::set<TopicId> readers;
  bool raw = false;
};

std::vector<ServiceEndpoints> service_endpoints() {
  using enum TopicId;
  return {
      {"dynamics", {state, status, event}, {command, event, fault}},  // event: lockstep fault holds
      {"sensors", {vector_measurement, gyro_measurement, event}, {state, event, fault}},
      {"estimator", {estimate, event}, {vector_measurement, gyro_measurement, command, event, fault}},
      {"controller", {command, status, event}, {event, state, estimate, fault}},
      {"recorder", {}, {kAllTopics.begin(), kAllTopics.end()}, true},
      {"monitor", {event, fault}, {state, estimate, event, status, fault}},
      {"operator", {fault}, {event}},
  };
}

/// Creates a writer (or reader) of `topic`; true if the vendor allowed it.
bool can_create(const Bus& bus, TopicId topic, bool writer, bool raw = false) {
  try {
    if (raw) {
      RawReader r = bus.raw_reader(topic, [](std::span<const std::uint8_t>) {});
      return true;
    }
    return visit_topic(topic, [&](auto tag) {
      using T = typename decltype(tag)::type;
      if (writer) {
        Writer<T> w = bus.writer<T>();
      } else {
        Reader<T> r = bus.reader<T>();
      }
      return true;
    });
  } catch (const BusError&) {
    return false;
  }
}

TEST_P(DdsSecurity, EveryServiceMayCreateItsEndpointsAndNoOthers) {
  const BackendKind backend = GetParam();
  const std::uint32_t domain = backend == BackendKind::fastdds ? 102 : 103;
  for (const ServiceEndpoints& s : service_endpoints()) {
    SCOPED_TRACE(s.identity);
    const Bus bus(secure_config(backend, domain, s.identity));
    for (const TopicId t : s.writers) {
      EXPECT_TRUE(can_create(bus, t, true)) << "writer of " << topic_name(t);
    }
    for (const TopicId t : s.readers) {
      EXPECT_TRUE(can_create(bus, t, false, s.raw)) << "reader of " << topic_name(t);
    }
    const std::optional<Grant> grant = grant_of(s.identity);
    ASSERT_TRUE(grant.has_value());
    for (const TopicId t : kAllTopics) {
      const bool may_publish = std::find(grant->publish.begin(), grant->publish.end(), t) != grant->publish.end();
      const bool may_subscribe =
          std::find(grant->subscribe.begin(), grant->subscribe.end(), t) != grant->subscribe.end();
      EXPECT_TRUE(may_publish || !s.writers.contains(t)) << "the grant lacks a writer the service makes";
      EXPECT_TRUE(may_subscribe || !s.readers.contains(t)) << "the grant lacks a reader the service makes";
      if (!may_publish) {
        EXPECT_FALSE(can_create(bus, t, true)) << "the vendor allowed a writer of " << topic_name(t);
      }
      if (!may_subscribe) {
        EXPECT_FALSE(can_create(bus, t, false)) << "the vendor allowed a reader of " << topic_name(t);
      }
    }
  }
}

TEST_P(DdsSecurity, TheSensorsIdentityCannotWriteCommands) {
  const BackendKind backend = GetParam();
  const Bus bus(secure_config(backend, backend == BackendKind::fastdds ? 102 : 103, "sensors"));
  try {
    Writer<ActuatorCommand> w = bus.writer<ActuatorCommand>();
    ADD_FAILURE() << "the sensors identity made a command writer";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("qvsim/command"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Writer<messages::VectorMeasurement> w = bus.writer<messages::VectorMeasurement>());
}

INSTANTIATE_TEST_SUITE_P(Vendors, DdsSecurity, ::testing::Values(BackendKind::fastdds, BackendKind::cyclone),
                         [](const auto& p) { return std::string(backend_name(p.param)); });

}  // namespace
}  // namespace qvsim::bus
