// The SHA-256 (FIPS 180-4) of a file, as `shafts batch` records it for each
// input of a scene: 64 lowercase hex digits. Computed by OpenSSL's EVP
// interface (libcrypto), the file streamed through it in 64 KiB chunks.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace shafts {

// The file's SHA-256 in lowercase hex, or nothing when the file cannot be read
// (missing, a directory, a read error): batch records such an input as null and
// the render reports why. Throws std::runtime_error, with a one-line message
// naming the file and the EVP call, when OpenSSL itself fails.
std::optional<std::string> sha256_file(const std::filesystem::path& p);

}  // namespace shafts
