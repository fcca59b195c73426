#include "observers.hpp"

#include "adaptive_stop.hpp"
#include "bulk_packing.hpp"
#include "clogging.hpp"
#include "columns.hpp"
#include "fields.hpp"
#include "key_area.hpp"
#include "kinetic_energy.hpp"
#include "outlet_flow.hpp"
#include "pile_structure.hpp"

namespace hopper {

std::vector<std::unique_ptr<Observer>> make_observers(const Scene& s, const std::string& out_dir) {
  std::vector<std::unique_ptr<Observer>> o;
  const bool hopper = s.kind == SceneKind::hopper;
  if (hopper) o.push_back(std::make_unique<OutletFlow>(s));
  if (hopper) o.push_back(std::make_unique<BulkPacking>(s));
  if (hopper && s.measure.key_area) o.push_back(std::make_unique<KeyArea>(s));
  if (hopper && s.measure.fields) o.push_back(std::make_unique<Fields>(s, out_dir));
  if (hopper && s.measure.columns) o.push_back(std::make_unique<Columns>(s));
  if (hopper && s.measure.structure) o.push_back(std::make_unique<PileStructure>(s));
  o.push_back(std::make_unique<KineticEnergy>());
  if (hopper && s.clog.detect) o.push_back(std::make_unique<Clogging>(s, out_dir));
  const bool adaptive = s.run.target_rel_error > 0 || s.run.max_transient_s > s.run.transient_s;
  if (hopper && adaptive) o.push_back(std::make_unique<AdaptiveStop>(s));  // last: it reads the others
  return o;
}

}  // namespace hopper
