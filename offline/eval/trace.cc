#include "offline/eval/trace.h"

#include <stdexcept>

#include "runtime/core/advisory/actions.h"

namespace acas::offline {

std::string trace_csv(const std::vector<Encounter>& encounters,
                      const std::vector<ActionTrace>& traces) {
  if (encounters.size() != traces.size()) {
    throw std::invalid_argument("trace: " + std::to_string(traces.size()) + " traces for " +
                                std::to_string(encounters.size()) + " encounters");
  }
  std::string out = "encounter,t,action,advisory\n";
  for (std::size_t i = 0; i < encounters.size(); ++i) {
    const std::string id = std::to_string(encounters[i].id);
    for (std::size_t t = 0; t < traces[i].size(); ++t) {
      const std::uint8_t action = traces[i][t];
      if (action >= advisory::kActionCount) {
        throw std::invalid_argument("trace: encounter " + id + " at t = " + std::to_string(t) +
                                    " s: action " + std::to_string(action) + " is not in 0..8");
      }
      out += id + ',' + std::to_string(t) + ',' + std::to_string(action) + ',' +
             advisory::action_name(action) + '\n';
    }
  }
  return out;
}

}  // namespace acas::offline
