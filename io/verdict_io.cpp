#include "io/verdict_io.hpp"

#include <fmt/format.h>

#include "core/input_error.hpp"
#include "io/json_file.hpp"

namespace hopper {

using nlohmann::json;

void write_verdict(const std::string& path, const VerdictFile& v) {
  json metrics = json::array();
  for (const auto& m : v.metrics)
    metrics.push_back({{"row", m.row},
                       {"name", m.name},
                       {"kind", m.kind},
                       {"unit", m.unit},
                       {"a", json_number(m.a)},
                       {"b", json_number(m.b)},
                       {"err_a", json_number(m.err_a)},
                       {"err_b", json_number(m.err_b)},
                       {"difference", json_number(m.difference)},
                       {"difference_err", json_number(m.difference_err)},
                       {"relative", json_number(m.relative)},
                       {"z", json_number(m.z)},
                       {"p_value", json_number(m.p_value)},
                       {"rms", json_number(m.rms)},
                       {"max_abs", json_number(m.max_abs)},
                       {"rel_rms", json_number(m.rel_rms)},
                       {"test", m.test},
                       {"not_compared", m.not_compared},
                       {"setting", m.setting},
                       {"verdict", m.verdict},
                       {"rule", m.rule},
                       {"reason", m.reason}});
  json prov = json::array();
  for (const auto& p : v.provenance)
    prov.push_back({{"row", p.row}, {"what", p.what}, {"a", p.a}, {"b", p.b}, {"equal", p.equal}});
  write_json_file(path, {{"a", v.a},
                         {"b", v.b},
                         {"tolerances", v.tolerances},
                         {"verdict", v.verdict},
                         {"overall_pass", v.overall_pass},
                         {"counts", {{"pass", v.pass}, {"fail", v.fail}, {"info", v.info}, {"settings", v.settings}}},
                         {"differences", v.differences},
                         {"provenance", prov},
                         {"metrics", metrics},
                         {"notes", v.notes}});
}

VerdictFile read_verdict(const std::string& path) {
  const json j = read_json_file(path, "the comparison verdict");
  VerdictFile v;
  try {
    v.a = j.at("a"), v.b = j.at("b"), v.tolerances = j.at("tolerances"), v.overall_pass = j.at("overall_pass");
    const json& c = j.at("counts");
    v.verdict = j.at("verdict"), v.pass = c.at("pass"), v.fail = c.at("fail"), v.info = c.at("info");
    v.settings = c.at("settings");
    v.differences = j.at("differences").get<std::vector<std::string>>();
    for (const auto& p : j.at("provenance")) v.provenance.push_back({p.at("row"), p.at("what"), p.at("a"), p.at("b"),
                                                                     p.at("equal")});
    for (const auto& m : j.at("metrics")) {
      auto n = [&](const char* k) { return number_or_nan(m.at(k)); };
      v.metrics.push_back({m.at("row"), m.at("name"), m.at("kind"), m.at("unit"), n("a"), n("b"), n("err_a"),
                           n("err_b"), n("difference"), n("difference_err"), n("relative"), n("z"), n("p_value"),
                           n("rms"), n("max_abs"), n("rel_rms"), m.at("test"), m.at("not_compared"), m.at("verdict"),
                           m.at("rule"), m.at("reason"), m.at("setting")});
    }
    v.notes = j.at("notes").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: not a comparison verdict (io/verdict_io.hpp): {}", path, e.what()));
  }
  return v;
}

}  // namespace hopper
