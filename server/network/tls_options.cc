#include "server/network/tls_options.h"

#include <arpa/inet.h>
#include <grpcpp/security/tls_certificate_provider.h>
#include <grpcpp/security/tls_credentials_options.h>

#include <fstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace rbplan::server {
namespace {

absl::Status Readable(const std::string& path, absl::string_view flag) {
  std::ifstream file(path);
  if (!file.good()) {
    return absl::InvalidArgumentError(absl::StrCat(flag, ": cannot read \"", path, "\""));
  }
  std::string first_line;
  std::getline(file, first_line);
  if (first_line.rfind("-----BEGIN ", 0) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, ": \"", path, "\" is not a PEM file (no -----BEGIN line first)"));
  }
  return absl::OkStatus();
}

}  // namespace

bool IsLoopbackHost(absl::string_view host) {
  if (absl::AsciiStrToLower(host) == "localhost") return true;
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  const std::string text(host);
  in_addr v4{};
  if (inet_pton(AF_INET, text.c_str(), &v4) == 1) {
    return (ntohl(v4.s_addr) >> 24) == 127;
  }
  in6_addr v6{};
  if (inet_pton(AF_INET6, text.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;
}

absl::Status TlsOptions::Validate(absl::string_view host) const {
  if (cert_path.empty() != key_path.empty()) {
    return absl::InvalidArgumentError(
        cert_path.empty() ? "--tls-key: needs --tls-cert (the certificate chain it belongs to)"
                          : "--tls-cert: needs --tls-key (its private key)");
  }
  if (!client_ca_path.empty() && cert_path.empty()) {
    return absl::InvalidArgumentError(
        "--tls-client-ca: needs --tls-cert and --tls-key (mutual TLS is TLS first)");
  }
  if (reload_interval < absl::Seconds(1) || reload_interval == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--tls-reload-interval: must be finite and >= 1s, got ",
        absl::FormatDuration(reload_interval)));
  }
  if (enabled()) {
    for (const auto& [path, flag] : {std::pair{cert_path, "--tls-cert"},
                                     std::pair{key_path, "--tls-key"},
                                     std::pair{client_ca_path, "--tls-client-ca"}}) {
      if (path.empty()) continue;
      if (absl::Status status = Readable(path, flag); !status.ok()) return status;
    }
  } else if (!insecure && !IsLoopbackHost(host)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--host: ", host,
        " is reachable from other machines, and without --tls-cert/--tls-key every call "
        "(beliefs, observations, actions) would cross the network in plaintext; give a "
        "certificate, or --insecure to serve plaintext there on purpose (e.g. behind a "
        "TLS-terminating proxy)"));
  }
  return absl::OkStatus();
}

std::shared_ptr<grpc::ServerCredentials> TlsOptions::ServerCredentials() const {
  if (!enabled()) return grpc::InsecureServerCredentials();
  const auto interval = static_cast<unsigned int>(absl::ToInt64Seconds(reload_interval));
  auto provider = std::make_shared<grpc::experimental::FileWatcherCertificateProvider>(
      key_path, cert_path, client_ca_path, interval);
  grpc::experimental::TlsServerCredentialsOptions options(provider);
  options.watch_identity_key_cert_pairs();
  if (mutual()) {
    options.watch_root_certs();
    options.set_cert_request_type(GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  } else {
    options.set_cert_request_type(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  }
  return grpc::experimental::TlsServerCredentials(options);
}

}  // namespace rbplan::server
