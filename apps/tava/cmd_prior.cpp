// `tava prior learn` and `tava prior show`: informed priors over the human's weights.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include "cli.hpp"
#include "tava/core/config.hpp"
#include "tava/core/error.hpp"
#include "tava/stats/csv.hpp"
#include "tava/study/files.hpp"
#include "tava/study/prior_file.hpp"
#include "tava/study/prior_learning.hpp"
#include "tava/study/study.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

namespace {

// An action index of the study's task: an integer in [0, n − 1].
int action_field(const stats::CsvTable& t, std::size_t row, std::size_t col, int actions) {
  const double v = t.number(row, col);
  if (v != std::floor(v) || v < 0.0 || v > actions - 1) {
    throw InvalidInput(t.where(row, col) + ": " + t.at(row, col) + " is not an action of the study (0.." +
                       std::to_string(actions - 1) + ")");
  }
  return static_cast<int>(v);
}

// "health 0.8, time 0.2": a belief's mean weight per objective.
std::string mean_text(const WeightBelief& belief, const Scenario& scenario) {
  std::string text;
  const Weights mean = belief.mean();
  for (int k = 0; k < scenario.num_objectives(); ++k) {
    text += (k ? ", " : "") + scenario.objectives()[k].name + " " + format_value(mean[k]);
  }
  return text;
}

double unit_field(const stats::CsvTable& t, std::size_t row, std::size_t col) {
  const double v = t.number(row, col);
  if (v < 0.0 || v > 1.0) throw InvalidInput(t.where(row, col) + ": " + t.at(row, col) + " is outside [0, 1]");
  return v;
}

void write_prior(const std::string& path, const nlohmann::json& doc) {
  if (path.empty() || path == "-") {
    std::cout << doc.dump(2) << '\n';
    return;
  }
  study::write_file_atomic(path, doc.dump(2) + "\n");
}

}  // namespace

void add_prior_command(CLI::App& app) {
  auto* prior = app.add_subcommand("prior", "informed priors over the human's reward weights");
  prior->require_subcommand(1);

  struct LearnOptions {
    std::string trials, missions, out = "-", study = "exp2";
  };
  auto learn = std::make_shared<LearnOptions>();
  auto* cmd = prior->add_subcommand(
      "learn",
      "learn an informed prior from earlier participants: the IRL from the uniform prior over each "
      "participant's trials, averaged (model.md §6)");
  cmd->add_option("--trials", learn->trials, "trials.csv (data.md)")->required();
  cmd->add_option("--missions", learn->missions,
                  "missions.csv with the pre-mission trust (default: beside trials.csv)");
  cmd->add_option("--out", learn->out, "the prior file to write (JSON; - for standard output)")->capture_default_str();
  cmd->add_option("--study", learn->study,
                  "the study whose task and model constants (kappa, grid step, behaviour) to use: exp1, exp2 or a "
                  "study file")
      ->capture_default_str();
  cmd->callback([learn] {
    const study::Study st = study::load_study(learn->study);
    const Scenario scenario = st.scenario();
    const fs::path missions_path =
        learn->missions.empty() ? fs::path(learn->trials).parent_path() / "missions.csv" : fs::path(learn->missions);
    const stats::CsvTable missions = stats::read_csv(missions_path);
    const stats::CsvTable trials = stats::read_csv(learn->trials);

    // Pre-mission trust per (participant, mission): the trust behind the choice at the first site.
    std::map<std::pair<std::string, std::string>, double> initial;
    {
      const auto p = missions.column("participant"), m = missions.column("mission"),
                 t = missions.column("initial_trust");
      for (std::size_t r = 0; r < missions.num_rows(); ++r) {
        initial[{missions.at(r, p), missions.at(r, m)}] = unit_field(missions, r, t);
      }
    }
    const auto cp = trials.column("participant"), cm = trials.column("mission"), cs = trials.column("site"),
               cr = trials.column("recommendation"), ca = trials.column("action"), ct = trials.column("trust_report"),
               cscan = trials.column("after_scan");
    std::map<std::string, std::vector<study::ChoiceObservation>> by_participant;
    std::vector<std::string> order;
    std::string last_key;
    double last_report = 0.0;
    for (std::size_t r = 0; r < trials.num_rows(); ++r) {
      const std::string& participant = trials.at(r, cp);
      const std::string key = participant + "\x1f" + trials.at(r, cm);
      if (key != last_key) {
        const auto it = initial.find({participant, trials.at(r, cm)});
        if (it == initial.end()) {
          throw InvalidInput(trials.where(r) + ": participant " + participant + " mission " + trials.at(r, cm) +
                             " has no row in " + missions_path.string());
        }
        if (trials.number(r, cs) != 1.0) {
          throw InvalidInput(trials.where(r) + ": a mission's trials must start at site 1 and be in order");
        }
        last_report = it->second;
        last_key = key;
      }
      if (!by_participant.count(participant)) order.push_back(participant);
      by_participant[participant].push_back({action_field(trials, r, cr, scenario.num_actions()),
                                             action_field(trials, r, ca, scenario.num_actions()), last_report,
                                             unit_field(trials, r, cscan)});
      last_report = unit_field(trials, r, ct);
    }
    std::vector<std::vector<study::ChoiceObservation>> participants;
    for (const auto& id : order) participants.push_back(by_participant[id]);
    auto grid = std::make_shared<const WeightGrid>(scenario.num_objectives(), st.model.grid_step);
    const WeightBelief learned = study::learn_prior(participants, scenario, st.model, grid);
    const std::string description = "learned by 'tava prior learn' from " + learn->trials + " (" +
                                    std::to_string(participants.size()) + " participants, " +
                                    std::to_string(trials.num_rows()) + " trials)";
    write_prior(learn->out, study::prior_to_json(learned, scenario, description));
    if (learn->out != "-") {
      std::cerr << "learned a prior from " << participants.size() << " participants (" << trials.num_rows()
                << " trials); mean weights " << mean_text(learned, scenario) << "; wrote " << learn->out << '\n';
    }
  });

  struct ShowOptions {
    std::string name = "informed", step = "0.05", out = "-", study = "exp2";
  };
  auto show = std::make_shared<ShowOptions>();
  auto* show_cmd =
      prior->add_subcommand("show", "print a named prior (uniform, informed) or a prior file as a prior file");
  show_cmd->add_option("name", show->name, "uniform, informed or a prior file")->capture_default_str();
  show_cmd->add_option("--step", show->step, "grid step over the weight simplex")->capture_default_str();
  show_cmd
      ->add_option("--study", show->study, "the study whose objectives the prior is over: exp1, exp2 or a study file")
      ->capture_default_str();
  show_cmd->add_option("--out", show->out, "file to write (- for standard output)")->capture_default_str();
  show_cmd->callback([show] {
    const Scenario scenario = study::load_study(show->study).scenario();
    auto grid = std::make_shared<const WeightGrid>(
        scenario.num_objectives(),
        parse_number("--step", show->step, model_range::grid_step.lo, model_range::grid_step.hi));
    const WeightBelief belief = study::make_prior(show->name, scenario, grid);
    const std::string description =
        show->name == "informed"
            ? "tava's default informed prior (an assumption: no public file holds the paper's). A discretised "
              "Beta(8.06, 1.94) over the health weight: density at the grid points, normalised. The continuous "
              "Beta has mean 0.806, the paper's reported mean; the discretised one has the mean below."
            : "prior '" + show->name + "'";
    write_prior(show->out, study::prior_to_json(belief, scenario, description));
  });
}

}  // namespace tava::cli
