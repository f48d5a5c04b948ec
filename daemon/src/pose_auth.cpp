#include "licd/daemon/pose_auth.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/sha.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace licd::daemon {
namespace {

constexpr std::size_t kLengthOffset = 6;  // u16 length of the binary pose datagram
constexpr std::string_view kCredentialPrefix = "credential:";

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

std::array<std::uint8_t, kPoseAuthTagSize> hmac_sha256(const PoseAuthKey& key, std::span<const std::uint8_t> bytes) {
  std::array<std::uint8_t, kPoseAuthTagSize> tag{};
  unsigned int length = 0;
  HMAC(EVP_sha256(), key.secret.data(), static_cast<int>(key.secret.size()), bytes.data(), bytes.size(), tag.data(),
       &length);
  return tag;
}

// The path a key source names: a systemd credential or a file.
bool key_path(const std::string& source, std::string& path, std::string& error) {
  if (source.rfind(kCredentialPrefix, 0) != 0) {
    path = source;
    return true;
  }
  const std::string name = source.substr(kCredentialPrefix.size());
  const char* dir = std::getenv("CREDENTIALS_DIRECTORY");
  if (name.empty() || name.find('/') != std::string::npos) {
    error = "pose key " + source + ": a credential name must be non-empty and contain no '/'";
    return false;
  }
  if (dir == nullptr || *dir == '\0') {
    error = "pose key " + source + ": $CREDENTIALS_DIRECTORY is not set (LoadCredential= in the unit?)";
    return false;
  }
  path = std::string(dir) + "/" + name;
  return true;
}

std::string octal_mode(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode & 07777));
  return text;
}

}  // namespace

std::optional<PoseAuthKey> make_pose_auth_key(std::span<const std::uint8_t> secret, std::string& error) {
  if (secret.size() < kPoseAuthMinKeyBytes || secret.size() > kPoseAuthMaxKeyBytes) {
    error = "pose key: " + std::to_string(secret.size()) + " bytes; " + std::to_string(kPoseAuthMinKeyBytes) +
            ".." + std::to_string(kPoseAuthMaxKeyBytes) + " needed (e.g. head -c 32 /dev/urandom > KEY)";
    return std::nullopt;
  }
  PoseAuthKey key;
  key.secret.assign(secret.begin(), secret.end());
  std::array<std::uint8_t, SHA256_DIGEST_LENGTH> digest{};
  SHA256(key.secret.data(), key.secret.size(), digest.data());
  key.id = get_u32(digest.data());
  return key;
}

std::optional<PoseAuthKey> load_pose_auth_key(const std::string& source, std::string& error) {
  error.clear();
  std::string path;
  if (!key_path(source, path, error)) return std::nullopt;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NOCTTY);
  if (fd < 0) {
    error = "pose key " + path + ": " + std::strerror(errno);
    return std::nullopt;
  }
  struct stat st {};
  std::vector<std::uint8_t> secret;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error = "pose key " + path + ": not a regular file";
  } else if ((st.st_mode & 077) != 0) {
    error = "pose key " + path + ": mode " + octal_mode(st.st_mode) +
            " lets group or others read or change it; refused (chmod 600 " + path + ")";
  } else if (st.st_size > static_cast<off_t>(kPoseAuthMaxKeyBytes + 1)) {
    error = "pose key " + path + ": larger than " + std::to_string(kPoseAuthMaxKeyBytes) + " bytes";
  } else {
    secret.resize(static_cast<std::size_t>(st.st_size));
    const ssize_t n = ::read(fd, secret.data(), secret.size());
    if (n != static_cast<ssize_t>(secret.size())) error = "pose key " + path + ": short read";
  }
  ::close(fd);
  if (!error.empty()) return std::nullopt;
  if (!secret.empty() && secret.back() == '\n') secret.pop_back();
  auto key = make_pose_auth_key(secret, error);
  OPENSSL_cleanse(secret.data(), secret.size());
  if (!key) error = path + ": " + error;
  return key;
}

void append_pose_auth(std::vector<std::uint8_t>& datagram, const PoseAuthKey& key) {
  put_u32(datagram, kPoseAuthMagic);
  put_u32(datagram, key.id);
  const auto tag = hmac_sha256(key, datagram);
  datagram.insert(datagram.end(), tag.begin(), tag.end());
}

std::string_view to_string(PoseAuthVerdict verdict) {
  switch (verdict) {
    case PoseAuthVerdict::kAuthentic: return "authentic";
    case PoseAuthVerdict::kUnauthenticated: return "unauthenticated";
    case PoseAuthVerdict::kOtherKey: return "signed with another key";
    case PoseAuthVerdict::kForged: return "forged (HMAC mismatch)";
  }
  return "?";
}

PoseAuthResult verify_pose_auth(std::span<const std::uint8_t> bytes, const PoseAuthKey& key) {
  PoseAuthResult result;
  if (bytes.size() < kLengthOffset + 2 + kPoseAuthTrailerSize) return result;
  const std::size_t length = static_cast<std::size_t>(bytes[kLengthOffset]) |
                             (static_cast<std::size_t>(bytes[kLengthOffset + 1]) << 8);
  if (bytes.size() != length + kPoseAuthTrailerSize) return result;
  const std::uint8_t* trailer = bytes.data() + length;
  if (get_u32(trailer) != kPoseAuthMagic) return result;
  if (get_u32(trailer + 4) != key.id) {
    result.verdict = PoseAuthVerdict::kOtherKey;
    return result;
  }
  const auto tag = hmac_sha256(key, bytes.first(length + 8));
  if (CRYPTO_memcmp(tag.data(), trailer + 8, kPoseAuthTagSize) != 0) {
    result.verdict = PoseAuthVerdict::kForged;
    return result;
  }
  result.verdict = PoseAuthVerdict::kAuthentic;
  result.datagram = bytes.first(length);
  return result;
}

}  // namespace licd::daemon
