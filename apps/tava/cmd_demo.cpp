// `tava demo`: one simulated mission per strategy, printed site by site in brief.
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/core/layout.hpp"
#include "tava/sim/participant.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/prior_file.hpp"

namespace tava::cli {

void add_demo_command(CLI::App& app) {
  struct Options {
    std::string seed = "1", prior = "uniform", weight = "0.8", sites = "40";
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("demo", "in-silico demo: one simulated participant, one mission per strategy");
  cmd->add_option("--seed", opt->seed, "root seed of the layout and the participant's draws")->capture_default_str();
  cmd->add_option("--prior", opt->prior, "the robot's prior: uniform, informed or a prior file")->capture_default_str();
  cmd->add_option("--health-weight", opt->weight, "the simulated participant's true health weight, [0, 1]")
      ->capture_default_str();
  cmd->add_option("--sites", opt->sites, "sites per mission")->capture_default_str();
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    const auto seed = static_cast<std::uint64_t>(parse_integer("--seed", opt->seed, 0, 9007199254740991L));
    const double w = parse_number("--health-weight", opt->weight, 0.0, 1.0);
    LayoutOptions layout_options;
    layout_options.sites = static_cast<int>(parse_integer("--sites", opt->sites, 1, layout_range::kMaxSites));
    auto scenario = std::make_shared<const Scenario>(search_and_threat());
    auto grid = std::make_shared<const WeightGrid>(2, ModelConfig{}.grid_step);
    auto prior = std::make_shared<const WeightBelief>(study::make_prior(opt->prior, *scenario, grid));
    const MissionLayout layout = generate_layout(seed, layout_options);

    sim::Participant human;
    human.theta = {60.0, 30.0, 15.0, 35.0};
    human.weights = {w, 1.0 - w};

    nlohmann::json missions = nlohmann::json::array();
    if (!opt->json) {
      std::cout << "tava demo: a simulated participant (true health weight " << w
                << ", trust parameters 60, 30, 15, 35)\n"
                << "searches " << layout.sites() << " sites with each strategy; the robot starts from the "
                << opt->prior << " prior (mean health weight " << prior->mean()[0] << ").\n"
                << "Per site: R = recommendation, H = human's choice (0 alone, 1 armored robot), * = threat.\n\n";
    }
    for (Strategy strategy :
         {Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner, Strategy::aligned}) {
      SessionConfig config;
      config.scenario = scenario;
      config.strategy = strategy;
      config.prior = prior;
      if (strategy == Strategy::aligned) config.robot_weights = human.weights;
      Rng rng = Rng::derive(seed, {1});  // the same participant draws for every strategy
      const sim::MissionRun run = sim::run_mission(human, config, layout, rng);
      study::MissionRow m;
      m.preference = run.preference;
      study::fill_measures(m, *scenario, run.records);
      missions.push_back({{"strategy", std::string(to_string(strategy))},
                          {"initial_trust", run.initial_trust},
                          {"average_trust", m.average_trust},
                          {"end_trust", m.end_trust},
                          {"agreements", m.agreements},
                          {"end_health", m.end_amounts[0]},
                          {"time_used_s", m.end_amounts[1]},
                          {"performance", m.performance},
                          {"estimated_health_weight", m.estimated_weights[0]}});
      if (opt->json) continue;
      std::string r, h, threat;
      for (const auto& rec : run.records) {
        r += static_cast<char>('0' + rec.recommendation);
        h += static_cast<char>('0' + rec.action);
        threat += rec.threat ? '*' : ' ';
      }
      char line[256];
      std::snprintf(line, sizeof line,
                    "%-21s trust %.2f -> %.2f (mean %.2f)  agreements %2d/%d  health %3.0f  time %4.0f s  "
                    "performance %.1f  estimated w_health %.2f\n",
                    std::string(to_string(strategy)).c_str(), run.initial_trust, m.end_trust, m.average_trust,
                    m.agreements, layout.sites(), m.end_amounts[0], m.end_amounts[1], m.performance,
                    m.estimated_weights[0]);
      std::cout << line << "  R " << r << "\n  H " << h << "\n    " << threat << "\n";
    }
    if (opt->json) {
      std::cout << nlohmann::json{{"seed", seed},
                                  {"prior", opt->prior},
                                  {"true_health_weight", w},
                                  {"missions", missions}}
                       .dump()
                << '\n';
    }
  });
}

}  // namespace tava::cli
