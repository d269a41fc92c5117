#include "bus/keystore.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "bus/security.hpp"
#include "process/run_to_end.hpp"

namespace qvsim::bus {
namespace {

namespace fs = std::filesystem;

constexpr int kValidityYears = 10;

/// Runs `openssl ARGS...` (found on PATH) and returns its standard output. Throws KeystoreError with
/// its standard error when it cannot be run or exits non-zero.
std::string openssl(const std::vector<std::string>& args) {
  process::Finished run;
  try {
    run = process::run_to_end(process::Tool{.program = "openssl", .args = args, .search_path = true});
  } catch (const std::runtime_error& e) {
    throw KeystoreError(std::string("keystore: ") + e.what() + " (is it installed and on PATH?)");
  }
  if (run.exit_code != 0) {
    std::string& err = run.err;
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) {
      err.pop_back();
    }
    std::string command = "openssl";
    for (const std::string& a : args) {
      command += " " + a;
    }
    throw KeystoreError("keystore: `" + command + "` failed (exit code " + std::to_string(run.exit_code) + ")" +
                        (err.empty() ? std::string() : ": " + err));
  }
  return run.out;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  if (!out.flush()) {
    throw KeystoreError("keystore: cannot write " + path.string());
  }
}

/// An empty file only the owner may read and write, for openssl to fill (a key is never readable
/// by others, not even while it is being written).
void create_private_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw KeystoreError("keystore: cannot create " + path.string() + ": " + std::strerror(errno));
  }
  ::close(fd);
}

void make_dir(const fs::path& path, fs::perms perms) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) {
    throw KeystoreError("keystore: cannot create the folder " + path.string() + ": " + ec.message());
  }
  fs::permissions(path, perms, ec);
}

struct Validity final {
  std::string not_before;  ///< "YYYY-MM-DDThh:mm:ss" UTC
  std::string not_after;
  long days = 0;  ///< for openssl -days
};

Validity validity_from_now() {
  using namespace std::chrono;
  const auto now = floor<seconds>(system_clock::now());
  const auto today = floor<days>(now);
  const year_month_day ymd(today);
  year_month_day end = ymd + years(kValidityYears);
  if (!end.ok()) {  // 29 February
    end = end.year() / end.month() / last;
  }
  const auto format = [](sys_seconds t) {
    const auto d = floor<days>(t);
    const year_month_day date(d);
    const hh_mm_ss time(t - d);
    std::array<char, 32> buffer{};
    std::snprintf(buffer.data(), buffer.size(), "%04d-%02u-%02uT%02ld:%02ld:%02lld", static_cast<int>(date.year()),
                  static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()),
                  static_cast<long>(time.hours().count()), static_cast<long>(time.minutes().count()),
                  static_cast<long long>(time.seconds().count()));
    return std::string(buffer.data());
  };
  const sys_days end_day(end);
  return Validity{format(now), format(end_day + (now - today)), (end_day - today).count()};
}

std::string topics_xml(const char* element, const std::vector<TopicId>& topics) {
  if (topics.empty()) {
    return "";
  }
  std::string xml = "        <" + std::string(element) + "><topics>";
  for (const TopicId t : topics) {
    xml += "<topic>" + std::string(topic_name(t)) + "</topic>";
  }
  return xml + "</topics></" + element + ">\n";
}

/// Clear-signs `xml` with the CA into `signed_path` (through a temporary file next to it).
void sign(const fs::path& dir, const std::string& xml, const fs::path& signed_path) {
  fs::path unsigned_path = signed_path;
  unsigned_path.replace_extension(".xml.tmp");
  write_text(unsigned_path, xml);
  try {
    openssl({"smime", "-sign", "-text", "-in", unsigned_path.string(), "-out", signed_path.string(), "-signer",
             (dir / "ca" / "cert.pem").string(), "-inkey", (dir / "ca" / "key.pem").string()});
  } catch (...) {
    fs::remove(unsigned_path);
    throw;
  }
  fs::remove(unsigned_path);
}

void make_identity(const fs::path& dir, const std::string& name, std::string_view role, const Validity& validity) {
  const fs::path mine = dir / name;
  make_dir(mine, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                     fs::perms::others_exec);
  const fs::path key = mine / "key.pem";
  const fs::path csr = mine / "cert.csr.tmp";
  const fs::path cert = mine / "cert.pem";
  create_private_file(key);
  openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key.string()});
  openssl({"req", "-new", "-key", key.string(), "-out", csr.string(), "-subj", "/C=XX/O=qvsim/CN=" + name, "-sha256"});
  openssl({"x509", "-req", "-in", csr.string(), "-CA", (dir / "ca" / "cert.pem").string(), "-CAkey",
           (dir / "ca" / "key.pem").string(), "-CAserial", (dir / "ca" / "serial.srl").string(), "-CAcreateserial",
           "-out", cert.string(), "-days", std::to_string(validity.days), "-sha256"});
  fs::remove(csr);
  // The subject exactly as the certificate carries it, in the RFC 2253 form the vendors compare.
  std::string subject = openssl({"x509", "-in", cert.string(), "-noout", "-subject", "-nameopt", "RFC2253"});
  while (!subject.empty() && (subject.back() == '\n' || subject.back() == '\r')) {
    subject.pop_back();
  }
  if (subject.starts_with("subject=")) {
    subject.erase(0, std::strlen("subject="));
  }
  if (subject != subject_name(name)) {
    throw KeystoreError("keystore: " + cert.string() + " has the subject '" + subject + "', expected '" +
                        subject_name(name) + "'");
  }
  sign(dir, permissions_xml(subject, role, validity.not_before, validity.not_after), mine / "permissions.p7s");
}

void check_name(std::string_view name) {
  try {
    require_identity_name(name);
  } catch (const BusError&) {
    throw KeystoreError("keystore: identity name '" + std::string(name) +
                        "' must be 1..32 characters of a-z, 0-9, '_' and '-'");
  }
  if (name == "ca") {
    throw KeystoreError("keystore: 'ca' is the CA's folder, not an identity name");
  }
}

}  // namespace

std::string governance_xml() {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n"
         "      <domains><id_range><min>0</min><max>" +
         std::to_string(kMaxSecureDomainId) +
         "</max></id_range></domains>\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string permissions_xml(std::string_view subject, std::string_view role, std::string_view not_before,
                            std::string_view not_after) {
  const std::optional<Grant> grant = grant_of(role);
  if (!grant) {
    throw KeystoreError("keystore: unknown role '" + std::string(role) + "'");
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\"qvsim_" +
         std::string(role) + "\">\n      <subject_name>" + std::string(subject) +
         "</subject_name>\n"
         "      <validity><not_before>" +
         std::string(not_before) + "</not_before><not_after>" + std::string(not_after) +
         "</not_after></validity>\n"
         "      <allow_rule>\n"
         "        <domains><id_range><min>0</min><max>" +
         std::to_string(kMaxSecureDomainId) + "</max></id_range></domains>\n" + topics_xml("publish", grant->publish) +
         topics_xml("subscribe", grant->subscribe) +
         "      </allow_rule>\n"
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
}

void init_keystore(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir / "ca" / "key.pem", ec) || fs::exists(dir / "governance.p7s", ec)) {
    throw KeystoreError("keystore: " + dir.string() + " already holds a keystore (remove it first, or add identities "
                        "with `qvsim keystore add`)");
  }
  const Validity validity = validity_from_now();
  const fs::path ca = dir / "ca";
  make_dir(ca, fs::perms::owner_all);
  create_private_file(ca / "key.pem");
  openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", (ca / "key.pem").string()});
  openssl({"req", "-new", "-x509", "-key", (ca / "key.pem").string(), "-out", (ca / "cert.pem").string(), "-days",
           std::to_string(validity.days), "-subj", "/C=XX/O=qvsim/CN=qvsim CA", "-sha256"});
  sign(dir, governance_xml(), dir / "governance.p7s");
  for (const Grant& g : security_grants()) {
    make_identity(dir, std::string(g.role), g.role, validity);
  }
}

void add_identity(const fs::path& dir, std::string_view name, std::string_view role) {
  check_name(name);
  if (!grant_of(role)) {
    std::string roles;
    for (const Grant& g : security_grants()) {
      roles += (roles.empty() ? "" : ", ") + std::string(g.role);
    }
    throw KeystoreError("keystore: unknown role '" + std::string(role) + "' (roles: " + roles + ")");
  }
  std::error_code ec;
  for (const char* file : {"ca/cert.pem", "ca/key.pem", "governance.p7s"}) {
    if (!fs::is_regular_file(dir / file, ec)) {
      throw KeystoreError("keystore: " + (dir / file).string() + " is missing (make the keystore with `qvsim keystore "
                          "init " + dir.string() + "`)");
    }
  }
  if (fs::exists(dir / name, ec)) {
    throw KeystoreError("keystore: identity '" + std::string(name) + "' exists already (" + (dir / name).string() + ")");
  }
  make_identity(dir, std::string(name), role, validity_from_now());
}

}  // namespace qvsim::bus
