// Command-line errors as the README promises them: one line naming the option and what it
// allows, one line pointing at --help, exit code 2 (CLI11's own codes, 104-114, are not
// part of the interface). Help and version requests still exit 0.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <vector>
#include <string>

namespace hopper::cli {

// Validators whose failure message says what is allowed: "0 is outside [1, 256]",
// "'abc' is not an integer in [0, 9007199254740992]".
CLI::Validator integer_in(std::int64_t lo, std::int64_t hi);
CLI::Validator positive_number();
CLI::Validator one_of(std::vector<std::string> names);

// Prints the error (or the help/version text) and returns the exit code: 2 for an error.
int report_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv);

}  // namespace hopper::cli
