#include "net/command_line.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>

namespace vrc::net {

namespace {
// Optimal string alignment distance.
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// The flags a command takes, and the subcommands it has: what an argument it did not expect may have meant.
std::vector<std::string> names_of(const CLI::App& app, bool flags) {
  std::vector<std::string> out;
  if (flags) {
    for (const CLI::Option* o : app.get_options()) {
      for (const std::string& l : o->get_lnames()) out.push_back("--" + l);
      for (const std::string& s : o->get_snames()) out.push_back("-" + s);
    }
  } else {
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      out.push_back(sub->get_name());
  }
  return out;
}
}  // namespace

std::optional<std::string> nearest(const std::string& given, const std::vector<std::string>& candidates) {
  // One of them itself (given where it means nothing, or twice): no slip to point out.
  if (std::find(candidates.begin(), candidates.end(), given) != candidates.end()) return std::nullopt;
  const std::size_t allowed = given.size() <= 4 ? 1 : given.size() <= 8 ? 2 : 3;
  std::optional<std::string> best;
  std::size_t best_d = allowed + 1;
  for (const std::string& c : candidates)
    if (const std::size_t d = distance(given, c); d < best_d) best = c, best_d = d;
  return best;
}

int exit_after_parse_error(CLI::App& app, const CLI::ParseError& e, const std::string& program) {
  const int code = app.exit(e);
  // Whatever the error (a flag the command lacks, or one it requires, which
  // CLI11 checks first), what it did not take may be a slip.
  // The deepest subcommand given is the one the arguments were meant for.
  const CLI::App* command = &app;
  while (!command->get_subcommands().empty()) command = command->get_subcommands().front();
  for (std::string arg : app.remaining(true)) {
    const bool flag = arg.starts_with("-");
    if (flag) arg = arg.substr(0, arg.find('='));
    std::vector<std::string> names = names_of(*command, flag);
    if (flag && command != &app)
      for (std::string& n : names_of(app, true)) names.push_back(std::move(n));
    if (const auto near = nearest(arg, names))
      std::fprintf(stderr, "%s\n", fmt::format("{}: did you mean {}?", program, *near).c_str());
  }
  return code;
}

}  // namespace vrc::net
