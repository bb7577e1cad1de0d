#include "cmd_keygen.h"

#include <cstdio>
#include <memory>

#include "net/curve_keys.h"

namespace vrc::cli {

void add_keygen_command(CLI::App& app) {
  auto base = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "keygen",
      "Make a CURVE key pair for a cluster with security.curve on: NAME.key (secret, mode 0600) and NAME.pub");
  sub->add_option("--out", *base, "NAME: writes NAME.key and NAME.pub (never over existing files)")->required();
  sub->footer(
      "Prints the public key on stdout. List it in the cluster config (master.public_key, a [[slaves]] entry's\n"
      "public_key, or a [[clients]] entry); give the daemon its NAME.key (key_file in the config, or --key-file),\n"
      "and a client `vrc orbit --key NAME.key --master-key MASTER.pub`.");
  sub->callback([base] {
    const net::CurveKeyPair pair = net::generate_key_pair();
    net::write_key_files(*base, pair);
    std::fprintf(stderr, "vrc: wrote %s.key (secret, mode 0600) and %s.pub\n", base->c_str(), base->c_str());
    std::printf("%s\n", pair.public_key.c_str());
  });
}

}  // namespace vrc::cli
