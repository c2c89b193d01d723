#include "src/auth.h"

#include <grpc/grpc_security.h>
#include <grpcpp/security/server_credentials.h>
#include <openssl/crypto.h>
#include <openssl/sha.h>
#include <spdlog/spdlog.h>

#include <array>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace gearrattle::server {
namespace {

constexpr std::string_view kAuthorizationKey = "authorization";
constexpr std::string_view kBearerPrefix = "Bearer ";
constexpr std::string_view kPathKey = ":path";
// Probes and load balancers call health without credentials.
constexpr std::string_view kExemptPrefix = "/grpc.health.v1.Health/";

std::string_view Trimmed(std::string_view text) {
  constexpr std::string_view kSpace = " \t\r\n";
  const std::size_t begin = text.find_first_not_of(kSpace);
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(kSpace);
  return text.substr(begin, end - begin + 1);
}

std::string ReadWholeFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw std::runtime_error(std::string("cannot open ") + what + " " + path);
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw std::runtime_error(std::string("cannot read ") + what + " " + path);
  return content.str();
}

std::string_view View(const grpc::string_ref& text) { return {text.data(), text.size()}; }

// Plaintext listening port with an auth-metadata processor. gRPC's own
// InsecureServerCredentials() aborts in SetAuthMetadataProcessor; its core credentials do
// take a processor, so this does what it would: create them, attach the check, add the
// port. The processor lives as long as the core credentials (their destroy hook). That
// the insecure transport then runs the processor is gRPC core behaviour, not C++ API:
// tests/fault/test_access.py checks it on every build (gRPC 1.51 here).
class PlaintextWithCheckCredentials final : public grpc::ServerCredentials {
 public:
  explicit PlaintextWithCheckCredentials(std::shared_ptr<grpc::AuthMetadataProcessor> check)
      : check_(std::move(check)) {}

  void SetAuthMetadataProcessor(
      const std::shared_ptr<grpc::AuthMetadataProcessor>& processor) override {
    check_ = processor;
  }

 private:
  int AddPortToServer(const std::string& address, grpc_server* server) override {
    grpc_server_credentials* credentials = grpc_insecure_server_credentials_create();
    grpc_auth_metadata_processor hook{};
    hook.process = &Process;
    hook.destroy = [](void* state) {
      delete static_cast<std::shared_ptr<grpc::AuthMetadataProcessor>*>(state);
    };
    hook.state = new std::shared_ptr<grpc::AuthMetadataProcessor>(check_);
    grpc_server_credentials_set_auth_metadata_processor(credentials, hook);
    const int port = grpc_server_add_http2_port(server, address.c_str(), credentials);
    grpc_server_credentials_release(credentials);
    return port;
  }

  // The check is non-blocking, so it answers at once, on the calling thread.
  static void Process(void* state, grpc_auth_context* /*context*/, const grpc_metadata* md,
                      std::size_t count, grpc_process_auth_metadata_done_cb done,
                      void* user_data) {
    auto& check = *static_cast<std::shared_ptr<grpc::AuthMetadataProcessor>*>(state);
    grpc::AuthMetadataProcessor::InputMetadata input;
    for (std::size_t i = 0; i < count; ++i) {
      input.emplace(
          grpc::string_ref(reinterpret_cast<const char*>(GRPC_SLICE_START_PTR(md[i].key)),
                           GRPC_SLICE_LENGTH(md[i].key)),
          grpc::string_ref(reinterpret_cast<const char*>(GRPC_SLICE_START_PTR(md[i].value)),
                           GRPC_SLICE_LENGTH(md[i].value)));
    }
    grpc::AuthMetadataProcessor::OutputMetadata consumed;
    grpc::AuthMetadataProcessor::OutputMetadata response;
    const grpc::Status status = check->Process(input, nullptr, &consumed, &response);
    // What the check consumed (the token) is taken out of the call's metadata.
    std::vector<grpc_metadata> removed;
    for (const auto& [key, value] : consumed) {
      grpc_metadata entry{};
      entry.key = grpc_slice_from_copied_buffer(key.data(), key.size());
      entry.value = grpc_slice_from_copied_buffer(value.data(), value.size());
      removed.push_back(entry);
    }
    done(user_data, removed.data(), removed.size(), nullptr, 0,
         static_cast<grpc_status_code>(status.error_code()),
         status.ok() ? nullptr : status.error_message().c_str());
    for (grpc_metadata& entry : removed) {
      grpc_slice_unref(entry.key);
      grpc_slice_unref(entry.value);
    }
  }

  std::shared_ptr<grpc::AuthMetadataProcessor> check_;
};

}  // namespace

std::string ReadTokenFile(const std::string& path) {
  const std::string content = ReadWholeFile(path, "token file");
  std::string token(Trimmed(std::string_view(content).substr(0, content.find('\n'))));
  if (token.empty()) throw std::runtime_error("token file " + path + " holds no token");
  return token;
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  std::array<unsigned char, SHA256_DIGEST_LENGTH> digest_a{};
  std::array<unsigned char, SHA256_DIGEST_LENGTH> digest_b{};
  SHA256(reinterpret_cast<const unsigned char*>(a.data()), a.size(), digest_a.data());
  SHA256(reinterpret_cast<const unsigned char*>(b.data()), b.size(), digest_b.data());
  return CRYPTO_memcmp(digest_a.data(), digest_b.data(), digest_a.size()) == 0;
}

grpc::Status BearerTokenCheck::Process(const InputMetadata& auth_metadata,
                                       grpc::AuthContext* /*context*/,
                                       OutputMetadata* consumed_auth_metadata,
                                       OutputMetadata* /*response_metadata*/) {
  const auto path = auth_metadata.find(grpc::string_ref(kPathKey.data(), kPathKey.size()));
  const std::string_view method = path == auth_metadata.end() ? "" : View(path->second);
  if (method.starts_with(kExemptPrefix)) return grpc::Status::OK;

  const auto header = auth_metadata.find(
      grpc::string_ref(kAuthorizationKey.data(), kAuthorizationKey.size()));
  const char* problem = nullptr;
  if (header == auth_metadata.end() || !View(header->second).starts_with(kBearerPrefix)) {
    problem = "missing bearer token";
  } else if (!ConstantTimeEquals(View(header->second).substr(kBearerPrefix.size()), token_)) {
    problem = "wrong bearer token";
  } else {
    // The handlers have no use for the token: keep it out of their reach (and logs).
    if (consumed_auth_metadata != nullptr) {
      consumed_auth_metadata->emplace(std::string(kAuthorizationKey),
                                      std::string(View(header->second)));
    }
    return grpc::Status::OK;
  }
  spdlog::info("rpc={} status=UNAUTHENTICATED: {}", method.empty() ? "-" : method, problem);
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                      std::string(problem) + " (send \"authorization: Bearer <token>\")");
}

std::shared_ptr<grpc::ServerCredentials> MakeServerCredentials(const AccessOptions& options) {
  std::shared_ptr<grpc::AuthMetadataProcessor> check;
  if (!options.token.empty()) check = std::make_shared<BearerTokenCheck>(options.token);

  if (options.tls_cert_file.empty() != options.tls_key_file.empty()) {
    throw std::runtime_error("--tls-cert and --tls-key go together");
  }
  if (options.tls_cert_file.empty()) {
    if (check == nullptr) return grpc::InsecureServerCredentials();
    return std::make_shared<PlaintextWithCheckCredentials>(std::move(check));
  }
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({ReadWholeFile(options.tls_key_file, "TLS key"),
                                    ReadWholeFile(options.tls_cert_file, "TLS certificate")});
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::SslServerCredentials(ssl);
  if (check != nullptr) credentials->SetAuthMetadataProcessor(check);
  return credentials;
}

std::string DescribeAccess(const AccessOptions& options) {
  std::string text = options.tls_cert_file.empty() ? "plaintext" : "tls";
  if (!options.token.empty()) text += ", token";
  return text;
}

}  // namespace gearrattle::server
