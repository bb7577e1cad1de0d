#include "net/curve_keys.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <toml++/toml.h>
#include <unistd.h>
#include <zmq.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace vrc::net {

namespace {

constexpr std::size_t kKeyBytes = 32, kZ85Chars = 40;

std::string errno_text() { return std::strerror(errno); }

// Creates `path` with `mode` (never replacing a file) and writes `text`.
void write_new_file(const std::string& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) throw KeyError("cannot create " + path + ": " + errno_text());
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  const std::string why = errno_text();
  ::close(fd);
  if (!ok) throw KeyError("cannot write " + path + ": " + why);
}

toml::table parse_key_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(path)) throw KeyError(path + ": no such key file");
    throw KeyError(path + ": not a vrc key file: " + std::string(e.description()) + " (line " +
                   std::to_string(e.source().begin.line) + ")");
  }
}

std::string key_field(const toml::table& t, const std::string& path, const char* field) {
  const auto v = t[field].value<std::string>();
  if (!v) throw KeyError(path + ": " + field + " is missing");
  decode_key(*v, path + ": " + field);
  return *v;
}

}  // namespace

void require_curve_support() {
  if (!zmq_has("curve"))
    throw KeyError("this libzmq was built without CURVE (libsodium), so security.curve cannot be on");
}

CurveKeyPair generate_key_pair() {
  require_curve_support();
  std::array<char, kZ85Chars + 1> pub{}, sec{};
  if (zmq_curve_keypair(pub.data(), sec.data()) != 0) throw KeyError("zmq_curve_keypair failed: " + errno_text());
  return {pub.data(), sec.data()};
}

std::string decode_key(const std::string& z85, const std::string& what) {
  std::array<std::uint8_t, kKeyBytes> bytes{};
  if (z85.size() != kZ85Chars || !zmq_z85_decode(bytes.data(), z85.c_str()))
    throw KeyError(what + ": not a CURVE key (40 characters of Z85 text, as `vrc keygen` writes)");
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

std::string encode_key(const std::string& binary32) {
  if (binary32.size() != kKeyBytes) return "(" + std::to_string(binary32.size()) + " bytes, not a key)";
  std::array<char, kZ85Chars + 1> text{};
  zmq_z85_encode(text.data(), reinterpret_cast<const std::uint8_t*>(binary32.data()), kKeyBytes);
  return text.data();
}

void write_key_files(const std::string& base, const CurveKeyPair& pair) {
  const std::string key = base + ".key", pub = base + ".pub";
  for (const auto& p : {key, pub})
    if (std::filesystem::exists(p)) throw KeyError(p + " exists already: remove it first to make a new key pair");
  const std::string pub_line = "public_key = \"" + pair.public_key + "\"\n";
  write_new_file(key,
                 "# A CURVE key pair made by `vrc keygen`. Keep this file secret: it is who you are.\n" + pub_line +
                     "secret_key = \"" + pair.secret_key + "\"\n",
                 0600);
  write_new_file(pub, "# The public half of " + key + ": list it in the cluster config.\n" + pub_line, 0644);
}

CurveKeyPair read_key_pair_file(const std::string& path) {
  require_curve_support();  // to check that the halves belong together
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw KeyError(path + ": cannot read the key file: " + errno_text());
  if (st.st_mode & 077)
    throw KeyError(fmt::format("{}: the secret key file is open to group or others (mode {:03o}): chmod 600 it", path,
                               st.st_mode & 0777));
  const toml::table t = parse_key_file(path);
  CurveKeyPair pair{key_field(t, path, "public_key"), key_field(t, path, "secret_key")};
  std::array<char, kZ85Chars + 1> derived{};
  if (zmq_curve_public(derived.data(), pair.secret_key.c_str()) != 0 || pair.public_key != derived.data())
    throw KeyError(path + ": public_key is not the public half of secret_key");
  return pair;
}

std::string read_public_key_file(const std::string& path) {
  return key_field(parse_key_file(path), path, "public_key");
}

}  // namespace vrc::net
