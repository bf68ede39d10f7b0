#include "agents/dds/security_files.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>

namespace herding::dds {

namespace {

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreContext = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw SecurityError("security: " + path + ": " + what);
}

std::string lastOpensslError() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "no detail from OpenSSL";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot read it (") + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Bio memory(const std::string& bytes) { return Bio(BIO_new_mem_buf(bytes.data(), static_cast<int>(bytes.size()))); }

Cert loadCertificate(const std::string& path) {
  const std::string pem = readFile(path);
  Bio bio = memory(pem);
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(path, "not a PEM X.509 certificate (" + lastOpensslError() + ")");
  return cert;
}

std::string timeText(const ASN1_TIME* t) {
  Bio out(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(out.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

void checkValidity(X509* cert, const std::string& path) {
  if (X509_cmp_current_time(X509_get0_notBefore(cert)) > 0) {
    fail(path, "certificate not valid before " + timeText(X509_get0_notBefore(cert)));
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert)) < 0) {
    fail(path, "certificate expired on " + timeText(X509_get0_notAfter(cert)));
  }
}

Store storeWith(X509* ca) {
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  return store;
}

void checkIssuedBy(X509* cert, const std::string& path, X509* ca, const std::string& ca_path) {
  Store store = storeWith(ca);
  StoreContext context(X509_STORE_CTX_new());
  X509_STORE_CTX_init(context.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(context.get()) != 1) {
    fail(path, std::string("certificate not issued by the identity CA ") + ca_path + " (" +
                   X509_verify_cert_error_string(X509_STORE_CTX_get_error(context.get())) + ")");
  }
}

// The signed XML inside an S/MIME document, once its signature verifies against `ca`.
std::string verifiedContent(const std::string& path, X509* ca, const std::string& ca_path) {
  const std::string smime = readFile(path);
  Bio in = memory(smime);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) fail(path, "not an S/MIME signed document (" + lastOpensslError() + ")");
  Store store = storeWith(ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    fail(path, "signature does not verify against the permissions CA " + ca_path + " (" + lastOpensslError() + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string subjectOf(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string between(const std::string& text, const std::string& open, const std::string& close, std::size_t from,
                    std::size_t* end = nullptr) {
  const std::size_t a = text.find(open, from);
  if (a == std::string::npos) return {};
  const std::size_t b = text.find(close, a + open.size());
  if (b == std::string::npos) return {};
  if (end) *end = b + close.size();
  return text.substr(a + open.size(), b - a - open.size());
}

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

// Seconds since the epoch of an XML dateTime like 2026-12-11T17:18:10 (UTC), or -1.
long long parseUtc(const std::string& text) {
  std::tm tm{};
  std::istringstream in(text);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail()) return -1;
  return static_cast<long long>(timegm(&tm));
}

// The grant for `subject` in a permissions document must exist and be valid now. The plugin does
// the real enforcement; this only names what it would refuse without a word.
void checkGrant(const std::string& xml, const std::string& subject, const std::string& path) {
  std::size_t at = 0;
  std::size_t end = 0;
  while (true) {
    const std::string grant = between(xml, "<grant", "</grant>", at, &end);
    if (grant.empty()) break;
    at = end;
    if (trimmed(between(grant, "<subject_name>", "</subject_name>", 0)) != subject) continue;
    const std::string not_before = trimmed(between(grant, "<not_before>", "</not_before>", 0));
    const std::string not_after = trimmed(between(grant, "<not_after>", "</not_after>", 0));
    const long long now = static_cast<long long>(std::time(nullptr));
    const long long a = parseUtc(not_before);
    const long long b = parseUtc(not_after);
    if (a < 0 || b < 0) fail(path, "the grant for '" + subject + "' has no readable <validity>");
    if (now < a) fail(path, "the grant for '" + subject + "' is not valid before " + not_before);
    if (now > b) fail(path, "the grant for '" + subject + "' expired on " + not_after);
    return;
  }
  fail(path, "grants nothing to this identity's subject '" + subject + "'");
}

}  // namespace

SecurityFiles securityFilesFor(const std::string& dir, const std::string& identity) {
  const std::string base = dir.empty() || dir.back() == '/' ? dir : dir + "/";
  return {base + "identity_ca.pem",
          base + identity + "/cert.pem",
          base + identity + "/key.pem",
          base + "permissions_ca.pem",
          base + "governance.p7s",
          base + identity + "/permissions.p7s",
          ""};
}

void checkSecurityFiles(const SecurityFiles& files) {
  Cert identity_ca = loadCertificate(files.identity_ca);
  checkValidity(identity_ca.get(), files.identity_ca);
  Cert cert = loadCertificate(files.identity_certificate);
  checkValidity(cert.get(), files.identity_certificate);
  checkIssuedBy(cert.get(), files.identity_certificate, identity_ca.get(), files.identity_ca);
  if (!files.subject.empty() && subjectOf(cert.get()) != files.subject) {
    fail(files.identity_certificate, "certificate of '" + subjectOf(cert.get()) + "', not of this identity's '" +
                                         files.subject + "' (the keystore's roster.txt)");
  }

  const std::string key_pem = readFile(files.private_key);
  Bio key_bio = memory(key_pem);
  Key key(PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr));
  if (!key) fail(files.private_key, "not an unencrypted PEM private key (" + lastOpensslError() + ")");
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    fail(files.private_key, "does not belong to the certificate " + files.identity_certificate);
  }

  Cert permissions_ca = loadCertificate(files.permissions_ca);
  checkValidity(permissions_ca.get(), files.permissions_ca);
  const std::string governance = verifiedContent(files.governance, permissions_ca.get(), files.permissions_ca);
  if (governance.find("<domain_access_rules>") == std::string::npos) {
    fail(files.governance, "signed, but not a governance document (no <domain_access_rules>)");
  }
  const std::string permissions = verifiedContent(files.permissions, permissions_ca.get(), files.permissions_ca);
  checkGrant(permissions, subjectOf(cert.get()), files.permissions);
}

}  // namespace herding::dds
