#include "curve_flags.h"

namespace vrc::cli {

void CurveFlags::add_to(CLI::App& app, CLI::Option* master) {
  auto* key = app.add_option("--key", key_file,
                             "With --master: this client's CURVE key pair (NAME.key of `vrc keygen`), for a master "
                             "with security.curve on that lists its public key among [[clients]]");
  if (master) key->needs(master);
  auto* master_key = app.add_option("--master-key", master_key_file,
                                    "With --key: the master's public key file (NAME.pub of `vrc keygen`)")
                         ->needs(key);
  key->needs(master_key);
}

std::optional<ClientCurve> CurveFlags::load() const {
  if (key_file.empty()) return std::nullopt;
  return ClientCurve{net::read_key_pair_file(key_file), net::read_public_key_file(master_key_file)};
}

}  // namespace vrc::cli
