#include "offline/tune/reward_space.h"

namespace acas::offline::tune {

optimize::SearchSpace reward_search_space() {
  return {{"alert", "reversal", "cease_alert"},
          Eigen::VectorXd::Constant(3, -1.0),
          Eigen::VectorXd::Zero(3)};
}

}  // namespace acas::offline::tune
