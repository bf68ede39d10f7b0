#include "agents/dds/roster.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include "common/io/scenario_loader.h"

namespace herding::dds {

namespace {

constexpr const char* kUnsecuredPrefix = "herd_";
constexpr const char* kUnsecuredStandbyName = "herd_world_standby";

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw SecurityError("security: " + where + ": " + what);
}

// make-keys.sh makes 16 hex digits; any 8 or more will do, as long as they cannot read as one of
// the project's ids (a role, a1.., d1..).
bool isToken(const std::string& token) {
  static const std::regex pattern("[0-9a-f]{8,64}");
  static const std::regex id_like("world|standby|logger|attacker|[ad][0-9]+");
  return std::regex_match(token, pattern) && !std::regex_match(token, id_like);
}

std::string joined(const std::vector<std::string>& ids) {
  const std::string text = core::commaSeparated(ids);
  return text.empty() ? "nobody" : text;
}

}  // namespace

bool isRosterId(const std::string& id) {
  // world, standby, logger, or an agent's id as scenarios allow them (attacker, a1.., named
  // attackers, d1..): 1 to 32 letters, digits, '_' or '-'.
  static const std::regex pattern("[A-Za-z0-9_-]{1,32}");
  return std::regex_match(id, pattern);
}

Roster::Roster(const std::string& keystore_dir) {
  if (keystore_dir.empty()) return;
  dir_ = keystore_dir.back() == '/' ? keystore_dir : keystore_dir + "/";
  path_ = dir_ + kRosterFile;
  std::ifstream in(path_);
  if (!in) {
    fail(path_, std::string("cannot read it (") + std::strerror(errno) +
                    "); a keystore made before roles were hidden has none: make it again with "
                    "tools/security/make-keys.sh");
  }
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = path_ + ":" + std::to_string(number);
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string id, token, extra;
    if (!(fields >> id)) continue;  // blank or comment
    if (!(fields >> token) || (fields >> extra)) fail(where, "expected '<id> <token>', got '" + line + "'");
    if (!isRosterId(id)) {
      fail(where,
           "'" + id + "' is not an id (world, standby, logger, or an agent's: 1 to 32 letters, digits, '_' or '-')");
    }
    if (!isToken(token))
      fail(where, "the token of " + id + " must be 8 to 64 lowercase hex digits, not '" + token + "'");
    if (token_of_.count(id)) fail(where, id + " is listed twice");
    if (const auto other = id_of_.find(token); other != id_of_.end()) {
      fail(where, id + " has the token of " + other->second + " (each identity needs its own)");
    }
    token_of_[id] = token;
    id_of_[token] = id;
    ids_.push_back(id);
  }
  if (ids_.empty()) fail(path_, "lists no identity");
}

const std::string& Roster::tokenOf(const std::string& id) const {
  const auto it = token_of_.find(id);
  if (it == token_of_.end()) {
    fail(path_, "no identity for '" + id + "' (it has " + joined(ids_) +
                    "; make a keystore with them all: tools/security/make-keys.sh --defenders N, with --attackers M "
                    "for a1..aM or --attacker-ids A,B,.. for named attackers)");
  }
  return it->second;
}

std::string Roster::partitionOf(const std::string& id) const { return secured() ? tokenOf(id) : id; }

std::string Roster::participantNameOf(const std::string& id) const {
  if (secured()) return tokenOf(id);
  return id == "standby" ? kUnsecuredStandbyName : kUnsecuredPrefix + id;
}

std::optional<std::string> Roster::idOfParticipant(const std::string& name) const {
  if (secured()) {
    const auto it = id_of_.find(name);
    return it == id_of_.end() ? std::nullopt : std::optional<std::string>(it->second);
  }
  if (name == kUnsecuredStandbyName) return std::string("standby");
  const std::string prefix = kUnsecuredPrefix;
  if (name.rfind(prefix, 0) != 0 || !isRosterId(name.substr(prefix.size()))) return std::nullopt;
  return name.substr(prefix.size());
}

std::optional<std::string> Roster::idOfPartition(const std::string& partition) const {
  if (!secured()) return isRosterId(partition) ? std::optional<std::string>(partition) : std::nullopt;
  const auto it = id_of_.find(partition);
  return it == id_of_.end() ? std::nullopt : std::optional<std::string>(it->second);
}

std::optional<SecurityFiles> Roster::securityFilesOf(const std::string& id) const {
  if (!secured()) return std::nullopt;
  SecurityFiles files = securityFilesFor(dir_, id);
  files.subject = "CN=" + tokenOf(id);
  return files;
}

}  // namespace herding::dds
