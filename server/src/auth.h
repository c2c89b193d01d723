// Who may call the server: optional TLS (certificate and key files) and optional
// bearer-token authentication (a token file), for plaintext and TLS ports alike.
//
// The token is checked by gRPC's auth-metadata hook, before any handler runs, so every
// service is covered (GearRattle and reflection) except grpc.health.v1.Health, which
// load balancers and probes must reach without credentials. A call without the header
// "authorization: Bearer <token>", or with another token, ends UNAUTHENTICATED. The
// token is compared in constant time and never logged.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <grpcpp/security/auth_metadata_processor.h>
#include <grpcpp/security/server_credentials.h>

namespace gearrattle::server {

struct AccessOptions {
  std::string tls_cert_file;  // PEM certificate chain; TLS when set (with tls_key_file)
  std::string tls_key_file;   // PEM private key
  std::string token;          // required bearer token; empty: no authentication
};

// The first line of `path` without surrounding whitespace. Throws std::runtime_error
// (naming the path, never the content) when the file cannot be read or holds no token.
std::string ReadTokenFile(const std::string& path);

// Equality whose running time does not depend on where the strings differ or on their
// lengths (both are hashed first), so that timing reveals nothing about the token.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// The check itself, for one call's metadata: OK, or UNAUTHENTICATED saying whether the
// token was missing or wrong (never what was sent).
class BearerTokenCheck final : public grpc::AuthMetadataProcessor {
 public:
  explicit BearerTokenCheck(std::string token) : token_(std::move(token)) {}
  // Cheap and non-blocking: run on the transport thread, no extra hop.
  bool IsBlocking() const override { return false; }
  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed_auth_metadata,
                       OutputMetadata* response_metadata) override;

 private:
  const std::string token_;
};

// TLS or plaintext credentials for a listening port, with the token check attached when
// options.token is set. Throws std::runtime_error when a TLS file cannot be read or only
// one of the two is given.
std::shared_ptr<grpc::ServerCredentials> MakeServerCredentials(const AccessOptions& options);

// "tls", "tls, token", "plaintext" or "plaintext, token": for the startup log line.
std::string DescribeAccess(const AccessOptions& options);

}  // namespace gearrattle::server
