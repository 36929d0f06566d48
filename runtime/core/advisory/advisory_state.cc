#include "runtime/core/advisory/advisory_state.h"

namespace acas::advisory {

namespace {

// A reversal is a sense opposite to the last sense this axis had in the encounter, even with
// CLEAR or COC cycles between them: the metric counts LEFT ... COC ... RIGHT as a reversal, so
// the reward must charge it too.
bool reverses(std::int8_t sense, std::int8_t& last) {
  if (sense == 0) {
    return false;
  }
  const bool flipped = last != 0 && sense != last;
  last = sense;
  return flipped;
}

}  // namespace

const char* action_name(std::uint8_t action) {
  static constexpr const char* kNames[kActionCount] = {"CLIMB-LEFT",   "CLIMB",   "CLIMB-RIGHT",
                                                       "LEFT",         "COC",     "RIGHT",
                                                       "DESCEND-LEFT", "DESCEND", "DESCEND-RIGHT"};
  return action < kActionCount ? kNames[action] : "INVALID";
}

AdvisoryEvents AdvisoryState::update(std::uint8_t action) {
  if (action >= kActionCount) {
    action = kClearOfConflict;
  }
  AdvisoryEvents events;
  events.alert = action != kClearOfConflict;
  events.cease = !events.alert && previous_action_ != kClearOfConflict;
  const bool vertical = reverses(vertical_sense(action), last_vertical_sense_);
  const bool horizontal = reverses(horizontal_sense(action), last_horizontal_sense_);
  events.reversal = vertical || horizontal;
  if (events.alert) {
    if (alert_seconds_ < kMaxAlertSeconds) {
      ++alert_seconds_;
    }
  } else {
    alert_seconds_ = 0;
  }
  previous_action_ = action;
  return events;
}

}  // namespace acas::advisory
