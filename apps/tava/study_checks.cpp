#include "study_checks.hpp"

#include <cmath>
#include <sstream>

#include "tava/sim/study_runner.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/duration.hpp"

namespace tava::cli {

std::vector<double> simulated_action_shares(const study::Study& study, int participants) {
  const sim::StudyRunner runner(study);
  const study::Schema schema(study.scenario());
  const auto columns = study::trial_column_names(schema);
  std::size_t action = 0;
  while (action < columns.size() && columns[action] != "action") ++action;
  std::vector<double> counts(study.task().actions.size(), 0.0);
  double total = 0;
  sim::RunOptions options;
  options.first = 0, options.last = participants;
  runner.run(options, [&](sim::ParticipantResult&& r) {
    std::istringstream lines(r.trials_csv);
    for (std::string line; std::getline(lines, line);) {
      std::size_t at = 0;
      for (std::size_t c = 0; c < action && at != std::string::npos; ++c) at = line.find(',', at) + 1;
      const int a = std::atoi(line.c_str() + at);
      if (a >= 0 && static_cast<std::size_t>(a) < counts.size()) counts[static_cast<std::size_t>(a)] += 1, ++total;
    }
  });
  for (auto& c : counts) c = total > 0 ? c / total : 1.0 / static_cast<double>(counts.size());
  return counts;
}

void print_study_checks(std::ostream& out, const study::Study& study) {
  const auto shares = simulated_action_shares(study);
  const study::Duration d = study::expected_duration(study, shares);
  const auto min = [](double s) { return std::to_string(static_cast<int>(std::lround(s / 60.0))); };
  std::string used;
  const auto task = study.task();
  for (std::size_t a = 0; a < shares.size(); ++a) {
    used += (used.empty() ? "" : ", ") + task.actions[a].id + " " +
            std::to_string(static_cast<int>(std::lround(100 * shares[a]))) + " %";
  }
  out << "expected duration: about " << min(d.total_s(study.missions())) << " min (" << min(d.before_s)
      << " before mission 1, " << min(d.mission_s) << " per mission of which " << min(d.waits_s)
      << " real waits; simulated choices: " << used << ")\n";
  for (const auto& w : study::study_warnings(study, d)) out << "warning: " << w << "\n";
}

}  // namespace tava::cli
