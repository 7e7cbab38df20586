#include "engine/app/sha256.h"

#include <openssl/err.h>
#include <openssl/evp.h>

#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

namespace shafts {
namespace {

// "SHA-256 of FILE: EVP_DigestUpdate failed (OpenSSL's reason)": one line, as main prints it.
[[noreturn]] void evp_failed(const char* call, const std::filesystem::path& p) {
  std::string msg = std::string("SHA-256 of ") + p.string() + ": " + call + " failed";
  if (unsigned long e = ERR_get_error(); e != 0) {
    char reason[256];
    ERR_error_string_n(e, reason, sizeof reason);
    msg += std::string(" (") + reason + ")";
  }
  ERR_clear_error();
  throw std::runtime_error(msg);
}

}  // namespace

std::optional<std::string> sha256_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return std::nullopt;
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx) evp_failed("EVP_MD_CTX_new", p);
  if (EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1) evp_failed("EVP_DigestInit_ex", p);
  std::vector<char> buf(1 << 16);
  while (f) {
    f.read(buf.data(), std::streamsize(buf.size()));
    if (f.gcount() > 0 && EVP_DigestUpdate(ctx.get(), buf.data(), size_t(f.gcount())) != 1)
      evp_failed("EVP_DigestUpdate", p);
  }
  // A read error (a directory reads as one): not a hash of what the file holds.
  if (f.bad()) return std::nullopt;
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_DigestFinal_ex(ctx.get(), digest, &len) != 1 || len != 32)
    evp_failed("EVP_DigestFinal_ex", p);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * len);
  for (unsigned int i = 0; i < len; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

}  // namespace shafts
