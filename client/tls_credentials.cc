#include "client/tls_credentials.h"

#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace rbplan::client {
namespace {

absl::StatusOr<std::string> ReadPem(const std::string& path, const char* what) {
  std::ifstream file(path, std::ios::binary);
  if (!file.good()) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": cannot read \"", path, "\""));
  }
  std::ostringstream text;
  text << file.rdbuf();
  if (text.str().find("-----BEGIN ") == std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": \"", path, "\" is not a PEM file (no -----BEGIN line)"));
  }
  return text.str();
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> TlsChannelCredentials(
    const TlsFiles& files) {
  if (files.cert_path.empty() != files.key_path.empty()) {
    return absl::InvalidArgumentError(files.cert_path.empty()
                                          ? "--tls-key: needs --tls-cert (its certificate)"
                                          : "--tls-cert: needs --tls-key (its private key)");
  }
  grpc::SslCredentialsOptions ssl;
  if (!files.ca_path.empty()) {
    absl::StatusOr<std::string> ca = ReadPem(files.ca_path, "--tls-ca");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *std::move(ca);
  }
  if (!files.cert_path.empty()) {
    absl::StatusOr<std::string> cert = ReadPem(files.cert_path, "--tls-cert");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadPem(files.key_path, "--tls-key");
    if (!key.ok()) return key.status();
    ssl.pem_cert_chain = *std::move(cert);
    ssl.pem_private_key = *std::move(key);
  }
  return grpc::SslCredentials(ssl);
}

}  // namespace rbplan::client
