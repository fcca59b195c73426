#include "observer.hpp"

namespace hopper {

const char* phase_name(PhaseKind k) {
  switch (k) {
    case PhaseKind::pour: return "pour";
    case PhaseKind::settle: return "settle";
    case PhaseKind::open: return "open";
    case PhaseKind::transient: return "transient";
    case PhaseKind::measure: return "measure";
    case PhaseKind::run: return "run";
    case PhaseKind::unclog: return "unclog";
  }
  return "?";
}

}  // namespace hopper
