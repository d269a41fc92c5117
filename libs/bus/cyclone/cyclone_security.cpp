#include "bus/cyclone/cyclone_security.hpp"

#include <dlfcn.h>

#include <filesystem>

#include <dds/dds.h>

#include "bus/security.hpp"

namespace qvsim::bus {
namespace {

namespace fs = std::filesystem;

/// Paths go into XML text and attributes.
std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// Full path of a security plugin library ("dds_security_auth" ...), next to the loaded libddsc.
fs::path plugin_path(const std::string& name) {
  Dl_info info{};
  // The address of a libddsc function tells which file the loader took it from.
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) == 0 || info.dli_fname == nullptr) {
    throw BusError("cyclone security: cannot find where libddsc was loaded from");
  }
  const fs::path dir = fs::canonical(info.dli_fname).parent_path();
  const std::string file = "lib" + name + ".so";
  for (const fs::path& candidate : {dir / "libddsc0debian" / file, dir / file}) {
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) {
      return candidate;
    }
  }
  throw BusError("cyclone security: plugin " + file + " not found in " + (dir / "libddsc0debian").string() + " or " +
                 dir.string() + " (Debian: package libddsc0debian)");
}

std::string library(const std::string& name, const char* init, const char* finalize) {
  return "<Library path=\"" + xml_escaped(plugin_path(name).string()) + "\" initFunction=\"" + init + "\" finalizeFunction=\"" +
         finalize + "\"/>";
}

std::string file_uri(const fs::path& p) { return xml_escaped("file:" + p.string()); }

}  // namespace

std::string cyclone_security_config(const BusConfig& config) {
  if (!config.security) {
    return "";
  }
  const SecurityFiles files = security_files(config);
  return "<CycloneDDS><Domain Id=\"any\"><Security><Authentication>" +
         library("dds_security_auth", "init_authentication", "finalize_authentication") + "<IdentityCA>" +
         file_uri(files.identity_ca) + "</IdentityCA><IdentityCertificate>" + file_uri(files.certificate) +
         "</IdentityCertificate><PrivateKey>" + file_uri(files.private_key) +
         "</PrivateKey></Authentication><AccessControl>" +
         library("dds_security_ac", "init_access_control", "finalize_access_control") + "<PermissionsCA>" +
         file_uri(files.identity_ca) + "</PermissionsCA><Governance>" + file_uri(files.governance) +
         "</Governance><Permissions>" + file_uri(files.permissions) + "</Permissions></AccessControl><Cryptographic>" +
         library("dds_security_crypto", "init_crypto", "finalize_crypto") +
         "</Cryptographic></Security></Domain></CycloneDDS>";
}

}  // namespace qvsim::bus
