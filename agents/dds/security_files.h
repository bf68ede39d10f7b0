#pragma once
// The files one process needs for DDS Security (PKI-DH authentication, permissions-based access
// control, AES-GCM encryption) and the checks that turn the plugins' silent refusals into clear
// errors. No DDS header: dds_entities.cpp turns these into participant properties.
#include <optional>
#include <stdexcept>
#include <string>

namespace herding::dds {

class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SecurityFiles {
  std::string identity_ca;           // trusted for identities
  std::string identity_certificate;  // this process's certificate, issued by identity_ca
  std::string private_key;           // its key
  std::string permissions_ca;        // signs governance and permissions
  std::string governance;            // S/MIME signed domain rules
  std::string permissions;           // S/MIME signed grant for this identity
  std::string subject;               // the certificate's subject the roster expects ("": any)
};

// The layout tools/security/make-keys.sh writes: DIR/{identity_ca,permissions_ca}.pem,
// DIR/governance.p7s and DIR/<identity>/{cert.pem,key.pem,permissions.p7s} (no subject: Roster::securityFilesOf
// gives the one its roster expects).
SecurityFiles securityFilesFor(const std::string& dir, const std::string& identity);

// What the plugins would refuse, said up front: a missing or unreadable file, a certificate that
// is expired, not yet valid, not issued by the identity CA or not matching its key, a document
// whose signature does not verify against the permissions CA, or permissions that grant nothing
// to this certificate's subject or are out of their validity, or a certificate whose subject is not
// the one the roster gives this identity. Throws SecurityError naming the file.
void checkSecurityFiles(const SecurityFiles& files);

}  // namespace herding::dds
