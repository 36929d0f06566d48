// Timestamps that manifests, reports and study files carry.
#pragma once

#include <string>

namespace acas::offline {

// Now, ISO 8601 UTC to the second: "2026-12-13T19:40:00Z".
std::string utc_now();

}  // namespace acas::offline
