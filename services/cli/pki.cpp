// libcrypto (OpenSSL 3) behind the few calls `beliefguard keys` makes; every handle is owned.
#include "pki.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <memory>

namespace beliefguard::cli::pki {

namespace {

template <auto Free>
struct Deleter {
  template <class T>
  void operator()(T* p) const {
    Free(p);
  }
};
using Bio = std::unique_ptr<BIO, Deleter<&BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<&EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<&X509_free>>;
using Name = std::unique_ptr<X509_NAME, Deleter<&X509_NAME_free>>;
using Ext = std::unique_ptr<X509_EXTENSION, Deleter<&X509_EXTENSION_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<&PKCS7_free>>;
using Bignum = std::unique_ptr<BIGNUM, Deleter<&BN_free>>;

[[noreturn]] void fail(const std::string& what) {
  std::string detail;
  for (unsigned long e = ERR_get_error(); e != 0; e = ERR_get_error()) {
    char buf[256];  // NOLINT(modernize-avoid-c-arrays): OpenSSL's own buffer contract
    ERR_error_string_n(e, buf, sizeof buf);
    detail += std::string(detail.empty() ? ": " : "; ") + buf;
  }
  throw PkiError("OpenSSL: " + what + " failed" + detail);
}

template <class T>
T* must(T* p, const std::string& what) {
  if (p == nullptr) fail(what);
  return p;
}
void must(int rc, const std::string& what) {
  if (rc != 1) fail(what);
}

Name make_name(const Subject& subject) {
  Name name(must(X509_NAME_new(), "X509_NAME_new"));
  for (const auto& [field, value] : subject)
    must(X509_NAME_add_entry_by_txt(name.get(), field.c_str(), MBSTRING_UTF8,
                                    reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1,
                                    0),
         "adding " + field + "=" + value + " to a subject");
  return name;
}

std::string bio_text(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

Bio memory_bio() { return Bio(must(BIO_new(BIO_s_mem()), "BIO_new")); }

Key new_key() { return Key(must(EVP_EC_gen("P-256"), "generating an EC P-256 key")); }

std::string key_pem(EVP_PKEY* key) {
  const Bio out = memory_bio();
  must(PEM_write_bio_PrivateKey(out.get(), key, nullptr, nullptr, 0, nullptr, nullptr),
       "writing a private key");
  return bio_text(out.get());
}

std::string cert_pem(X509* cert) {
  const Bio out = memory_bio();
  must(PEM_write_bio_X509(out.get(), cert), "writing a certificate");
  return bio_text(out.get());
}

Cert read_cert(const std::string& pem) {
  const Bio in(must(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())), "BIO_new_mem_buf"));
  return Cert(
      must(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr), "reading a certificate"));
}

Key read_key(const std::string& pem) {
  const Bio in(must(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())), "BIO_new_mem_buf"));
  return Key(
      must(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr), "reading a private key"));
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  const Ext ext(
      must(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value), std::string("extension ") + value));
  must(X509_add_ext(cert, ext.get(), -1), std::string("adding extension ") + value);
}

std::int64_t seconds_from_now(std::chrono::system_clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::seconds>(t - std::chrono::system_clock::now())
      .count();
}

// A certificate of `subject` for `key`, issued by `issuer` (nullptr: self-signed) and signed with
// `issuer_key`.
Cert make_cert(const Subject& subject,
               EVP_PKEY* key,
               X509* issuer,
               EVP_PKEY* issuer_key,
               const Validity& validity,
               bool authority) {
  Cert cert(must(X509_new(), "X509_new"));
  must(X509_set_version(cert.get(), 2), "X509_set_version");
  unsigned char serial[16];  // NOLINT(modernize-avoid-c-arrays): RAND_bytes' buffer
  must(RAND_bytes(serial, sizeof serial), "RAND_bytes");
  serial[0] &= 0x7f;  // a positive serial
  const Bignum bn(must(BN_bin2bn(serial, sizeof serial, nullptr), "BN_bin2bn"));
  must(BN_to_ASN1_INTEGER(bn.get(), X509_get_serialNumber(cert.get())), "setting the serial");
  must(X509_gmtime_adj(X509_getm_notBefore(cert.get()), seconds_from_now(validity.not_before)),
       "setting notBefore");
  must(X509_gmtime_adj(X509_getm_notAfter(cert.get()), seconds_from_now(validity.not_after)),
       "setting notAfter");
  const Name name = make_name(subject);
  must(X509_set_subject_name(cert.get(), name.get()), "X509_set_subject_name");
  must(X509_set_issuer_name(cert.get(),
                            issuer != nullptr ? X509_get_subject_name(issuer) : name.get()),
       "X509_set_issuer_name");
  must(X509_set_pubkey(cert.get(), key), "X509_set_pubkey");
  X509* ctx_issuer = issuer != nullptr ? issuer : cert.get();
  if (authority) {
    add_extension(cert.get(), ctx_issuer, NID_basic_constraints, "critical,CA:TRUE");
    add_extension(cert.get(), ctx_issuer, NID_key_usage,
                  "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_extension(cert.get(), ctx_issuer, NID_basic_constraints, "CA:FALSE");
    add_extension(cert.get(), ctx_issuer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_extension(cert.get(), ctx_issuer, NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), issuer_key, EVP_sha256()) <= 0) fail("signing a certificate");
  return cert;
}

}  // namespace

std::string rfc2253(const Subject& subject) {
  const Name name = make_name(subject);
  const Bio out = memory_bio();
  if (X509_NAME_print_ex(out.get(), name.get(), 0, XN_FLAG_RFC2253) < 0) fail("printing a subject");
  return bio_text(out.get());
}

transport::ParticipantKey participant_key(const Subject& subject) {
  const Name name = make_name(subject);
  unsigned char md[EVP_MAX_MD_SIZE];  // NOLINT(modernize-avoid-c-arrays): X509_NAME_digest's buffer
  unsigned int n = 0;
  must(X509_NAME_digest(name.get(), EVP_sha256(), md, &n), "hashing a subject");
  transport::ParticipantKey key{};
  key[0] = static_cast<std::uint8_t>(0x80 | (md[0] >> 1));
  for (std::size_t i = 1; i < key.size(); ++i)
    key[i] = static_cast<std::uint8_t>((md[i - 1] << 7) | (md[i] >> 1));
  return key;
}

Credential make_authority(const Subject& subject, const Validity& validity) {
  const Key key = new_key();
  const Cert cert = make_cert(subject, key.get(), nullptr, key.get(), validity, true);
  return {cert_pem(cert.get()), key_pem(key.get())};
}

Credential issue(const Credential& authority, const Subject& subject, const Validity& validity) {
  const Cert ca = read_cert(authority.certificate);
  const Key ca_key = read_key(authority.private_key);
  const Key key = new_key();
  const Cert cert = make_cert(subject, key.get(), ca.get(), ca_key.get(), validity, false);
  return {cert_pem(cert.get()), key_pem(key.get())};
}

std::string smime_sign(const std::string& text, const Credential& authority) {
  const Cert ca = read_cert(authority.certificate);
  const Key ca_key = read_key(authority.private_key);
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  const Bio in(
      must(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())), "BIO_new_mem_buf"));
  const Pkcs7 p7(must(PKCS7_sign(ca.get(), ca_key.get(), nullptr, in.get(), flags), "PKCS7_sign"));
  const Bio out = memory_bio();
  must(SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags), "SMIME_write_PKCS7");
  return bio_text(out.get());
}

}  // namespace beliefguard::cli::pki
