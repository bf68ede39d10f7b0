#pragma once
// Who plays which role, and the names that say so on the wire. DDS Security sends participant
// names, certificate subjects and permissions documents in clear (discovery and the handshake
// must work before anything is encrypted), so in a secured run none of them may spell an id or a
// role: each identity of the keystore has an opaque token (its certificate's CN, its participant
// name, and for an agent the partition it writes in), and only the keystore's roster
// (DIR/roster.txt, written by tools/security/make-keys.sh) ties tokens to ids. Unsecured runs keep
// the readable names: herd_world, herd_d1 and partition d1 (docs/architecture.md).
// No DDS header: the nodes pass these names to dds_entities.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agents/dds/security_files.h"

namespace herding::dds {

inline const char* kRosterFile = "roster.txt";

// The ids a roster may hold: world, standby, logger, and agents' ids (attacker, a1.., named
// attackers, d1..): 1 to 32 letters, digits, '_' or '-'.
bool isRosterId(const std::string& id);

class Roster {
 public:
  // Unsecured: today's readable names.
  Roster() = default;
  // The roster of the keystore `keystore_dir` (DIR/roster.txt), or the unsecured names when it is
  // empty. A missing or malformed roster throws SecurityError naming the file (and its line).
  explicit Roster(const std::string& keystore_dir);

  bool secured() const { return !dir_.empty(); }
  // The partition the agent `id` writes its commands and diagnostics in: its token, or `id`.
  // Throws SecurityError when a secured roster has no such identity.
  std::string partitionOf(const std::string& id) const;
  // The name the participant of `id` announces: its token, or herd_<id> (herd_world_standby for
  // the standby). Throws as partitionOf.
  std::string participantNameOf(const std::string& id) const;
  // Whose participant announces `name` (participantNameOf's inverse), if the roster knows.
  std::optional<std::string> idOfParticipant(const std::string& name) const;
  // Whose partition `partition` is (partitionOf's inverse), if the roster knows.
  std::optional<std::string> idOfPartition(const std::string& partition) const;
  // The identity files of `id` (DIR/<id>/, its certificate's subject CN=<token>); none unsecured.
  std::optional<SecurityFiles> securityFilesOf(const std::string& id) const;
  // Whether a secured roster has an identity for `id` (unsecured: every id has its names).
  bool holds(const std::string& id) const { return !secured() || token_of_.count(id) > 0; }
  // The ids it holds, in the file's order (unsecured: none).
  const std::vector<std::string>& ids() const { return ids_; }
  const std::string& path() const { return path_; }

 private:
  const std::string& tokenOf(const std::string& id) const;

  std::string dir_;
  std::string path_;
  std::vector<std::string> ids_;
  std::map<std::string, std::string> token_of_;  // id -> token
  std::map<std::string, std::string> id_of_;     // token -> id
};

}  // namespace herding::dds
