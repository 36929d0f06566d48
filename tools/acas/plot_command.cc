// `acas plot`: pictures. `policy` draws the advisory a model issues over a grid of intruder
// positions (the paper's policy plot); `training` draws the curves of an `acas train` log;
// `encounters` draws the first encounters of a set, top-down and altitude against time.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>

#include "offline/common/atomic_file.h"
#include "offline/eval/evaluate.h"
#include "offline/export/signing_key.h"
#include "offline/model/float_model_file.h"
#include "offline/plot/encounter_plot.h"
#include "offline/plot/line_chart.h"
#include "offline/plot/policy_plot.h"
#include "offline/quantize/quantize.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "offline/sim/uniform_generator.h"
#include "runtime/core/advisory/actions.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

struct PolicyPlotArgs {
  std::string model, pubkey, kernel, out, previous = "COC";
  bool int8 = false;
  std::size_t calibration_encounters = 200;
  offline::plot::PolicyPlotState state;
  int width = 900, height = 760;
};

struct TrainingPlotArgs {
  std::string log, out, title;
  int width = 900, height = 900;
};

struct EncounterPlotArgs {
  std::string set, out, title;
  std::size_t count = 36;
};

// 0..8 or an advisory name in any case ("coc", "Climb-Left").
std::uint8_t parse_action(const std::string& text) {
  std::string upper = text;
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  for (std::uint8_t a = 0; a < advisory::kActionCount; ++a) {
    if (upper == advisory::action_name(a) || upper == std::to_string(a)) {
      return a;
    }
  }
  std::string names;
  for (std::uint8_t a = 0; a < advisory::kActionCount; ++a) {
    names += (a == 0 ? "" : ", ") + std::string(advisory::action_name(a));
  }
  throw std::invalid_argument("--previous-action '" + text + "': give 0..8 or one of " + names);
}

void run_policy_plot(PolicyPlotArgs& a) {
  a.state.previous_action = parse_action(a.previous);
  offline::plot::validate(a.state);
  offline::plot::image_format_for(a.out);  // a wrong extension fails before any model work

  // A float model plotted --int8 is calibrated on what the float policy meets in flight.
  const offline::DynamicsConfig dynamics;
  const offline::GeneratedSet calibration = offline::generate_uniform_set(
      offline::UniformEncounterConfig{}, dynamics, a.calibration_encounters, std::nullopt, 1, 0);
  offline::FlyOptions options;
  options.dynamics = dynamics;
  const std::unique_ptr<LoadedPolicy> loaded =
      load_policy({.model = a.model,
                   .pubkey = a.pubkey,
                   .kernel = a.kernel,
                   .calibration_name = "uniform generator, seed 1",
                   .float_model_as_float = !a.int8},
                  calibration.encounters, options, a.calibration_encounters);
  const offline::PolicyFactory& policy = loaded->policy;
  const std::string title =
      std::filesystem::path(a.model).filename().string() + ": " + policy()->describe();
  const offline::plot::PolicyPlotResult result =
      offline::plot::render_policy_plot(policy, a.state, title, a.out, a.width, a.height);
  std::size_t alerts = 0;
  for (const std::uint8_t action : result.grid.actions) {
    alerts += action != advisory::kClearOfConflict && action != offline::plot::kNoAction ? 1 : 0;
  }
  std::cout << "wrote " << a.out << " (" << result.grid.cells << "x" << result.grid.cells
            << " cells, " << alerts << " alerting)\n";
}

void run_training_plot(const TrainingPlotArgs& a) {
  offline::plot::image_format_for(a.out);
  const offline::plot::TrainingLog log = offline::plot::read_training_log(a.log);
  if (log.train.empty() && log.eval.empty()) {
    throw std::runtime_error(a.log + ": no \"train\" or \"eval\" lines to plot");
  }
  const std::string title = a.title.empty() ? "Training: " + a.log : a.title;
  offline::plot::render_chart(offline::plot::training_chart(log, title), a.out, a.width, a.height);
  std::cout << "wrote " << a.out << " (" << log.train.size() << " training lines, "
            << log.eval.size() << " evaluations)\n";
}

// Flown under the dynamics the set was generated with, as `acas eval` flies it.
void run_encounter_plot(const EncounterPlotArgs& a) {
  offline::plot::image_format_for(a.out);
  const offline::EncounterSet set = offline::load_encounter_set(a.set);
  const std::string title = a.title.empty() ? std::filesystem::path(a.set).filename().string() +
                                                  ": " + offline::to_string(set.source) +
                                                  " encounters, seed " + std::to_string(set.seed)
                                            : a.title;
  const offline::plot::EncounterPlotResult result = offline::plot::render_encounter_plot(
      set.encounters, offline::generation_dynamics(set), a.count, title, a.out);
  std::cout << "wrote " << a.out << " (" << result.drawn << " of " << set.encounters.size()
            << " encounters, " << result.width << "x" << result.height << ")\n";
}

}  // namespace

void add_plot_commands(CLI::App& app) {
  auto* group =
      app.add_subcommand("plot", "Draw pictures of a policy, a training run or an encounter set");
  group->require_subcommand(1);

  auto* policy = group->add_subcommand(
      "policy", "The advisory a model issues over a top-down grid of intruder positions");
  auto p = std::make_shared<PolicyPlotArgs>();
  policy->add_option("--model", p->model, "Float model (.fmlp) or signed blob")
      ->required()
      ->check(CLI::ExistingFile);
  policy->add_option("--pubkey", p->pubkey, "Public key of a blob (PREFIX.pub)")
      ->check(CLI::ExistingFile);
  policy->add_flag("--int8", p->int8,
                   "Plot a float model through the int8 runtime engine (quantized here)");
  policy
      ->add_option("--calibration-encounters", p->calibration_encounters,
                   "Uniform encounters whose observations calibrate --int8")
      ->check(CLI::Range(1, 100000));
  policy->add_option("--kernel", p->kernel, "int8 kernel (default: the fastest this CPU runs)");
  policy->add_option("--range-ft", p->state.range_ft, "Half-width of the square, ft")
      ->capture_default_str();
  policy->add_option("--cells", p->state.cells, "Grid cells per side")->capture_default_str();
  policy->add_option("--own-speed", p->state.own_speed_ft_s, "Ownship ground speed, ft/s")
      ->capture_default_str();
  policy
      ->add_option("--intruder-speed", p->state.intruder_speed_ft_s, "Intruder ground speed, ft/s")
      ->capture_default_str();
  policy
      ->add_option("--relative-heading-deg", p->state.relative_heading_deg,
                   "Intruder track minus ownship track, clockwise (180: head-on)")
      ->capture_default_str();
  policy
      ->add_option("--relative-altitude-ft", p->state.relative_altitude_ft,
                   "Intruder altitude above the ownship, ft")
      ->capture_default_str();
  policy->add_option("--own-vz", p->state.own_vz_ft_s, "Ownship vertical rate, ft/s (up +)")
      ->capture_default_str();
  policy
      ->add_option("--intruder-vz", p->state.intruder_vz_ft_s,
                   "Intruder vertical rate, ft/s (up +)")
      ->capture_default_str();
  policy
      ->add_option("--previous-action", p->previous,
                   "Advisory of the previous cycle: 0..8 or a name (COC, CLIMB, DESCEND-LEFT...)")
      ->capture_default_str();
  policy
      ->add_option("--alert-seconds", p->state.alert_seconds,
                   "Seconds the previous advisory has been issued (needs one other than COC)")
      ->capture_default_str();
  policy->add_option("--width", p->width, "Image width, px")->capture_default_str();
  policy->add_option("--height", p->height, "Image height, px")->capture_default_str();
  policy->add_option("-o,--output", p->out, "Output image (.png or .svg)")->required();
  policy->callback([p] { run_policy_plot(*p); });

  auto* training = group->add_subcommand(
      "training", "Loss, training rates and evaluations of an `acas train` run over steps");
  auto t = std::make_shared<TrainingPlotArgs>();
  training->add_option("--log", t->log, "The run's log.jsonl")
      ->required()
      ->check(CLI::ExistingFile);
  training->add_option("--title", t->title, "Title (default: the log's path)");
  training->add_option("--width", t->width, "Image width, px")->capture_default_str();
  training->add_option("--height", t->height, "Image height, px")->capture_default_str();
  training->add_option("-o,--output", t->out, "Output image (.png or .svg)")->required();
  training->callback([t] { run_training_plot(*t); });

  auto* encounters = group->add_subcommand(
      "encounters", "The first encounters of a set: top-down tracks and altitude against time");
  auto e = std::make_shared<EncounterPlotArgs>();
  encounters->add_option("set", e->set, "Encounter set file")->required()->check(CLI::ExistingFile);
  encounters->add_option("--count", e->count, "Encounters to draw, from the first")
      ->check(CLI::Range(std::size_t{1}, std::size_t{400}))
      ->capture_default_str();
  encounters->add_option("--title", e->title, "Title (default: the file, its source and seed)");
  encounters->add_option("-o,--output", e->out, "Output image (.png or .svg)")->required();
  encounters->callback([e] { run_encounter_plot(*e); });
}

}  // namespace acas::cli
