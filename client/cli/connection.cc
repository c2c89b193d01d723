#include "connection.h"

#include <CLI/CLI.hpp>
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>
#include <grpcpp/support/client_interceptor.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "errors.h"

namespace gearrattle::cli {
namespace {

std::string ReadFileOrThrow(const std::string& path, const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw UsageError(flag + " = " + path + ": cannot open the file");
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

// The token, from --token-file (its first line) or $GEARRATTLE_TOKEN; empty: none.
std::string Token(const GlobalOptions& options) {
  std::string text;
  if (!options.token_file.empty()) {
    text = ReadFileOrThrow(options.token_file, "--token-file");
    text = text.substr(0, text.find('\n'));
  } else if (const char* variable = std::getenv("GEARRATTLE_TOKEN"); variable != nullptr) {
    text = variable;
  }
  const std::size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) {
    if (!options.token_file.empty()) throw UsageError("--token-file holds no token");
    return {};
  }
  return text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1);
}

// Adds the bearer token to every call's metadata. Call credentials would do the same
// but gRPC sends them only over TLS, and a token may also guard a plaintext loopback.
class BearerToken final : public grpc::experimental::Interceptor {
 public:
  explicit BearerToken(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->emplace("authorization", *header_);
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class BearerTokenFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenFactory(const std::string& token) : header_("Bearer " + token) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo* /*info*/) override {
    return new BearerToken(&header_);
  }

 private:
  const std::string header_;
};

}  // namespace

void AddAccessFlags(CLI::App* app, GlobalOptions* options) {
  app->add_flag("--tls", options->tls, "connect with TLS, trusting the system's roots");
  app->add_option("--tls-ca", options->tls_ca_file,
                  "connect with TLS, trusting the PEM roots in this file")
      ->envname("GEARRATTLE_TLS_CA")
      ->type_name("FILE");
  app->add_option("--token-file", options->token_file,
                  "send the bearer token on this file's first line (default: $GEARRATTLE_TOKEN)")
      ->type_name("FILE");
}

std::shared_ptr<grpc::Channel> OpenChannel(const GlobalOptions& options) {
  grpc::ChannelArguments arguments;
  // Chunks are far below 4 MiB, but a steady state with its orbit or a describe of a
  // future server may not be; the client has no reason to refuse a large answer.
  arguments.SetMaxReceiveMessageSize(-1);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (options.tls || !options.tls_ca_file.empty()) {
    grpc::SslCredentialsOptions ssl;
    if (!options.tls_ca_file.empty()) {
      ssl.pem_root_certs = ReadFileOrThrow(options.tls_ca_file, "--tls-ca");
    }
    credentials = grpc::SslCredentials(ssl);
  }
  const std::string token = Token(options);
  if (token.empty()) return grpc::CreateCustomChannel(options.server, credentials, arguments);
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> hooks;
  hooks.push_back(std::make_unique<BearerTokenFactory>(token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(options.server, credentials,
                                                                 arguments, std::move(hooks));
}

void ApplyDeadline(const GlobalOptions& options, std::optional<double> default_timeout_s,
                   grpc::ClientContext* context) {
  const std::optional<double> timeout_s = options.timeout_s ? options.timeout_s : default_timeout_s;
  if (!timeout_s) return;
  const auto timeout = std::chrono::duration_cast<std::chrono::system_clock::duration>(
      std::chrono::duration<double>(*timeout_s));
  context->set_deadline(std::chrono::system_clock::now() + timeout);
}

}  // namespace gearrattle::cli
