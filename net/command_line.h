// What the three programs do with a command line that did not parse:
// CLI11's message and exit code, and for an unknown flag (or subcommand) the
// nearest one the command takes, so that a slip of the keyboard costs a
// glance, not a trip through --help.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
class ParseError;
}  // namespace CLI

namespace vrc::net {

// The candidate closest to `given` by edit distance (insertions, deletions,
// substitutions and swaps of neighbours), if it is close enough to be a slip:
// at most 1 edit for up to 4 characters, 2 for up to 8, else 3. Ties go to
// the first candidate; none if `given` is itself a candidate.
std::optional<std::string> nearest(const std::string& given, const std::vector<std::string>& candidates);

// Prints CLI11's message for `e` (as app.exit does), then, for each argument
// the command did not take that is a near miss of one of its flags (or, not
// starting with '-', of its subcommands), "PROGRAM: did you mean --flag?";
// returns CLI11's exit code.
int exit_after_parse_error(CLI::App& app, const CLI::ParseError& e, const std::string& program);

}  // namespace vrc::net
