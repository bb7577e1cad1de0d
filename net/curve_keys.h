// CURVE keys (libzmq's CurveZMQ): Z85 text, 40 characters for 32 bytes, and
// the two files `vrc keygen` writes: NAME.key (the pair, mode 0600) and
// NAME.pub (the public half, for the cluster config).
#pragma once

#include <stdexcept>
#include <string>

namespace vrc::net {

struct KeyError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CurveKeyPair {
  std::string public_key;  // Z85
  std::string secret_key;  // Z85
};

// Throws KeyError when this libzmq was built without CURVE (libsodium).
void require_curve_support();

CurveKeyPair generate_key_pair();

// The 32 bytes of a Z85 key; throws KeyError naming `what` if it is not one.
std::string decode_key(const std::string& z85, const std::string& what);
std::string encode_key(const std::string& binary32);

// Writes base.key (mode 0600) and base.pub; refuses to overwrite either.
void write_key_files(const std::string& base, const CurveKeyPair& pair);

// base.key: both keys, which must belong together; the file must not be
// readable by group or others (as ssh insists). Throws KeyError naming the file.
CurveKeyPair read_key_pair_file(const std::string& path);
// base.pub (or a .key file): its public key.
std::string read_public_key_file(const std::string& path);

}  // namespace vrc::net
