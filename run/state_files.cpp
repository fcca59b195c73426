#include "run/state_files.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "core/binary_io.hpp"
#include "core/input_error.hpp"
#include "core/scene_params.hpp"
#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "io/sha256.hpp"

namespace hopper {
namespace {

constexpr const char* kPileMagic = "HOPPER-PILE-2";
// 3: the fields carry their psi_6 grid when measure.structure is on (issue 19); a version-2
// checkpoint of such a run would be misread, so every older one is refused.
constexpr const char* kCheckpointMagic = "HOPPER-CHECKPOINT-3";

void put_header(std::ostream& o, const char* magic, const std::string& hash, const std::string& engine) {
  o.write(magic, std::streamsize(std::char_traits<char>::length(magic)));
  bin::put_str(o, hash);
  bin::put_str(o, engine);
}

// Throws InputError unless the file is of this kind and engine and (when `hash` is not
// empty) was written for this hash; `mismatch` says what a different hash means.
void check_header(std::istream& in, const std::string& path, const char* magic, const char* what,
                  const std::string& hash, const std::string& engine, const std::string& mismatch) {
  bin::expect_magic(in, magic);
  std::string h, e;
  bin::get_str(in, h), bin::get_str(in, e);
  if (e != engine) throw InputError(fmt::format("{}: the {} was made by engine '{}', not '{}'", path, what, e, engine));
  if (!hash.empty() && h != hash) throw InputError(fmt::format("{}: {}", path, mismatch));
}

void put_fill(std::ostream& o, const FillInfo& f) {
  bin::put(o, f.n_small), bin::put(o, f.n_big), bin::put(o, f.mass_fraction_big), bin::put(o, f.pour_time_s),
      bin::put(o, f.settle_time_s), bin::put(o, std::uint8_t(f.settled)), bin::put(o, f.ke_per_grain),
      bin::put(o, f.pile_top_m);
  bin::put_str(o, f.pile_from);
}

void get_fill(std::istream& in, FillInfo& f) {
  std::uint8_t settled = 0;
  bin::get(in, f.n_small), bin::get(in, f.n_big), bin::get(in, f.mass_fraction_big), bin::get(in, f.pour_time_s),
      bin::get(in, f.settle_time_s), bin::get(in, settled), bin::get(in, f.ke_per_grain), bin::get(in, f.pile_top_m);
  bin::get_str(in, f.pile_from);
  f.settled = settled != 0;
}

// Reads with `body`; a std::runtime_error from a truncated or corrupt file becomes an
// InputError naming it.
template <class F>
void read_state_file(const std::string& path, const char* what, F&& body) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the {}", path, what));
  try {
    body(in);
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("{}: {}", path, e.what()));
  }
}

}  // namespace

std::string fill_hash(const Scene& s, std::string_view engine) {
  // The canonical TOML less the parameters that do not shape the pile (ParamSpec::shapes_pile);
  // a section with none that does goes whole, with the blank line that ends it. Lines of
  // lists ([[wall]], [[grain]]) are kept.
  std::istringstream in(canonical_toml(s));
  std::string line, section, kept = fmt::format("engine = {}\n", engine);
  bool section_kept = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[' && line[1] != '[') {
      section = line.substr(1, line.size() - 2);
      section_kept = section_shapes_pile(section);
    }
    if (!section_kept) continue;
    const auto eq = line.find(" = ");
    if (!line.empty() && line[0] != '[' && eq != std::string::npos) {
      const ParamSpec* p = find_param(section, std::string_view(line).substr(0, eq));
      if (p && !p->shapes_pile) continue;
    }
    kept += line + "\n";
  }
  return sha256_hex(kept);
}

void save_pile(const std::string& path, const Scene& s, const Simulator& sim, const FillInfo& f, const Rng& rng) {
  write_atomic(
      path,
      [&](std::ostream& o) {
        put_header(o, kPileMagic, fill_hash(s, sim.engine_name()), sim.engine_name());
        put_fill(o, f);
        bin::put(o, rng.state());
        sim.save_state(o);
      },
      true);
}

FillInfo load_pile(const std::string& path, const Scene& s, Simulator& sim, Rng& rng, bool any_fill) {
  FillInfo f;
  read_state_file(path, "pile file", [&](std::istream& in) {
    check_header(in, path, kPileMagic, "pile", any_fill ? "" : fill_hash(s, sim.engine_name()), sim.engine_name(),
                 "the pile was made from a different scene (fill hash differs: only what the fill does not shape may "
                 "change between fill and run: hopper.outlet_mm, [run], [clog], [measure], [output])");
    get_fill(in, f);
    std::array<std::uint64_t, 4> st;
    bin::get(in, st);
    rng.set_state(st);
    sim.load_state(in);
  });
  f.pile_from = path;
  return f;
}

void save_checkpoint(const std::string& path, const Scene& s, const Simulator& sim, const RunState& st,
                     const Rng& rng) {
  write_atomic(
      path,
      [&](std::ostream& o) {
        put_header(o, kCheckpointMagic, sha256_hex(canonical_toml(s)), sim.engine_name());
        put_fill(o, st.fill);
        bin::put(o, rng.state());
        bin::put(o, st.cursor);
        bin::put(o, std::uint64_t(st.phases.size()));
        for (const Phase& p : st.phases) bin::put(o, std::uint8_t(p.kind)), bin::put(o, p.samples);
        bin::put_vec(o, st.t_s);
        bin::put(o, std::uint64_t(st.observers->size()));
        for (const auto& ob : *st.observers) {
          std::ostringstream part;
          ob->save(part);
          bin::put_str(o, ob->name());
          bin::put_str(o, part.str());
        }
        sim.save_state(o);
      },
      true);
}

void load_checkpoint(const std::string& path, const Scene& s, Simulator& sim, RunState& st, Rng& rng) {
  read_state_file(path, "checkpoint", [&](std::istream& in) {
    check_header(in, path, kCheckpointMagic, "checkpoint", sha256_hex(canonical_toml(s)), sim.engine_name(),
                 "the checkpoint was written for a different scene (or other --set/--seed)");
    get_fill(in, st.fill);
    std::array<std::uint64_t, 4> rs;
    bin::get(in, rs);
    rng.set_state(rs);
    bin::get(in, st.cursor);
    std::uint64_t np = 0;
    bin::get(in, np);
    if (np > 1000000) throw std::runtime_error("checkpoint is corrupt (phase count)");
    st.phases.resize(np);
    for (Phase& p : st.phases) {
      std::uint8_t kind = 0;
      bin::get(in, kind), bin::get(in, p.samples);
      p.kind = PhaseKind(kind);
      if (kind > std::uint8_t(PhaseKind::unclog)) throw std::runtime_error("checkpoint is corrupt (phase kind)");
    }
    bin::get_vec(in, st.t_s);
    if (st.cursor.phase > st.phases.size()) throw std::runtime_error("checkpoint is corrupt (phase index)");
    for (const Phase& p : st.phases)
      if (p.samples < 0) throw std::runtime_error("checkpoint is corrupt (phase list)");
    std::uint64_t n = 0;
    bin::get(in, n);
    if (n != st.observers->size())
      throw InputError(fmt::format("{}: the checkpoint holds {} measurements, this scene makes {}", path, n,
                                   st.observers->size()));
    for (auto& ob : *st.observers) {
      std::string name, part;
      bin::get_str(in, name), bin::get_str(in, part);
      if (name != ob->name())
        throw InputError(fmt::format("{}: the checkpoint's measurement '{}' is not '{}'", path, name, ob->name()));
      std::istringstream pin(part);
      ob->load(pin);
    }
    sim.load_state(in);
  });
}

}  // namespace hopper
