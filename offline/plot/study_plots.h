// The plots of `acas tune report` (schemas/tune.md, "Report"): the objective by iteration (each
// trial and the best so far), slices of the refitted surrogate's mean +- 2 sd along each
// parameter through the best trial, and P(Alert) against P(NMAC) of every done trial with the
// score's targets marked.
#pragma once

#include <filesystem>
#include <vector>

#include "offline/tune/report.h"

namespace acas::offline::plot {

// Writes objective.png, surrogate-<parameter>.png (where at least 2 trials are done) and
// metrics.png into `dir` (created if missing); returns the files written.
std::vector<std::filesystem::path> write_study_plots(const tune::StudyReport& report,
                                                     const std::filesystem::path& dir);

}  // namespace acas::offline::plot
