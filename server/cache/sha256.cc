// Sha256Hex (declared in cache_key.h). The only file that talks to OpenSSL.
#include <openssl/evp.h>

#include <array>
#include <memory>
#include <stdexcept>

#include "cache/cache_key.h"

namespace gearrattle::server {
namespace {

struct DigestContextDeleter {
  void operator()(EVP_MD_CTX* context) const { EVP_MD_CTX_free(context); }
};
using DigestContext = std::unique_ptr<EVP_MD_CTX, DigestContextDeleter>;

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  // These calls fail only on allocation failure or a broken OpenSSL installation:
  // nothing a caller could handle, and a key must never be built from a partial digest.
  DigestContext context(EVP_MD_CTX_new());
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int digest_size = 0;
  if (context == nullptr || EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) != 1 ||
      EVP_DigestUpdate(context.get(), bytes.data(), bytes.size()) != 1 ||
      EVP_DigestFinal_ex(context.get(), digest.data(), &digest_size) != 1) {
    throw std::runtime_error("Sha256Hex: OpenSSL EVP SHA-256 failed");
  }
  constexpr char kHexDigits[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(std::size_t{2} * digest_size);
  for (unsigned int i = 0; i < digest_size; ++i) {
    hex.push_back(kHexDigits[digest[i] >> 4]);
    hex.push_back(kHexDigits[digest[i] & 0x0f]);
  }
  return hex;
}

}  // namespace gearrattle::server
