#include "cli_errors.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>

namespace hopper::cli {
namespace {

// std::from_chars over the whole text: "1.5", "2abc" and " 3" are not integers.
template <class T>
std::optional<T> parse_all(std::string_view s, bool* out_of_range = nullptr) {
  if (s.size() > 1 && s.front() == '+') s.remove_prefix(1);
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || end != s.data() + s.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range && out_of_range) *out_of_range = true;
  if (ec != std::errc()) return std::nullopt;
  return v;
}

std::string_view after(std::string_view s, std::string_view marker) {
  const auto at = s.find(marker);
  return at == std::string_view::npos ? std::string_view{} : s.substr(at + marker.size());
}

// The innermost subcommand on the command line, for the --help hint.
const CLI::App* innermost(const CLI::App& app) {
  const CLI::App* at = &app;
  for (auto subs = at->get_subcommands(); !subs.empty(); subs = at->get_subcommands()) at = subs.front();
  return at;
}

std::string command_list(const CLI::App& app) {
  std::string list;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    list += (list.empty() ? "" : ", ") + sub->get_name();
  return list;
}

// CLI11's wording, reworded to "what: why (what is allowed)".
std::string message(const CLI::App& app, const CLI::App& at, const CLI::ParseError& e, int argc, char** argv) {
  const std::string_view what = e.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    std::string out;
    for (std::string_view rest = after(what, "expected: "); !rest.empty();) {
      const auto sp = rest.find(' ');
      const std::string_view arg = rest.substr(0, sp);
      out += (out.empty() ? "" : "; ") + (arg.starts_with('-') ? fmt::format("{}: unknown option", arg)
                                                               : fmt::format("'{}': unexpected argument", arg));
      rest = sp == std::string_view::npos ? std::string_view{} : rest.substr(sp + 1);
    }
    return out;
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    if (&at == &app) {
      if (argc > 1 && argv[1][0] != '-')
        return fmt::format("'{}' is not a command (one of {})", argv[1], command_list(app));
      if (argc > 1)
        return fmt::format("{}: unknown option (the command comes first: one of {})", argv[1], command_list(app));
      return fmt::format("a command is required (one of {})", command_list(app));
    }
    const auto is = what.find(" is required");
    if (is != std::string_view::npos) {
      const std::string name(what.substr(0, is));
      for (const CLI::Option* o : at.get_options())
        if (o->get_name() == name) return fmt::format("{}: missing ({})", name, o->get_description());
      return name + ": missing";
    }
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    const std::string_view name = what.substr(0, what.find(':'));
    if (what.find(" missing") != std::string_view::npos) return fmt::format("{}: needs a value", name);
    if (what.find("At Most 1 ") != std::string_view::npos) return fmt::format("{}: given more than once", name);
  }
  return std::string(what);
}

}  // namespace

CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        bool out_of_range = false;
        const auto v = parse_all<std::int64_t>(s, &out_of_range);
        if (!v && !out_of_range) return fmt::format("'{}' is not an integer in [{}, {}]", s, lo, hi);
        if (out_of_range || *v < lo || *v > hi) return fmt::format("{} is outside [{}, {}]", s, lo, hi);
        return "";
      },
      fmt::format("in [{}, {}]", lo, hi));
}

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto v = parse_all<double>(s);
        if (!v || !std::isfinite(*v) || *v <= 0) return fmt::format("'{}' is not a number > 0", s);
        return "";
      },
      "> 0");
}

CLI::Validator one_of(std::vector<std::string> allowed) {
  std::string list;
  for (const auto& n : allowed) list += (list.empty() ? "" : ", ") + n;
  return CLI::Validator(
      [allowed, list](std::string& s) -> std::string {
        for (const auto& a : allowed)
          if (s == a) return "";
        return fmt::format("'{}' is not one of {}", s, list);
      },
      "one of " + list);
}

int report_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help, --version
  const CLI::App& at = *innermost(app);
  std::string path = at.get_name();
  for (const CLI::App* p = at.get_parent(); p; p = p->get_parent())
    path = (p->get_parent() ? p->get_name() : std::string("hopper")) + " " + path;
  if (&at == &app) path = "hopper";
  std::fflush(stdout);
  fmt::print(stderr, "error: {}\nrun '{} --help' for the options\n", message(app, at, e, argc, argv), path);
  return 2;
}

}  // namespace hopper::cli
