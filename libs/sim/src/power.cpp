#include "tava/sim/power.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "tava/core/error.hpp"
#include "tava/sim/sweep.hpp"
#include "tava/stats/csv.hpp"
#include "tava/stats/error.hpp"
#include "tava/study/measures.hpp"

namespace tava::sim {

const std::vector<std::string>& power_measures() {
  return study::simulated_measures();
}

stats::WideData wide_measure(const std::vector<ParticipantResult>& participants, const std::string& measure,
                             const std::vector<std::string>& strategies) {
  const study::Measure& m = study::measure(measure);
  const auto measure_of = [&](const study::MissionRow& row) {
    const auto v = m.value(row);
    if (!v) throw InvalidInput("power: measure '" + measure + "' has no value for simulated participants");
    return *v;
  };
  stats::WideData data;
  data.levels = strategies;
  for (const auto& p : participants) {
    data.participants.push_back(StudyRunner::participant_id(p.index));
    std::vector<double> row(strategies.size(), 0.0);
    for (const auto& mission : p.missions) {
      const auto at = std::find(strategies.begin(), strategies.end(), mission.strategy) - strategies.begin();
      row[at] = measure_of(mission);
    }
    data.values.insert(data.values.end(), row.begin(), row.end());
  }
  return data;
}

std::vector<ReplicationResult> run_power(const StudyRunner& runner, const PowerOptions& options) {
  SweepSpec spec;
  spec.participants = options.participants;
  spec.replications = options.replications;
  spec.seed = options.seed;
  spec.alpha = options.alpha;
  const std::vector<SweepCell> cells = sweep_cells(spec);
  SweepRunOptions run;
  run.first_replication = options.first_replication;
  run.last_replication = options.last_replication;
  run.threads = options.threads;
  run.progress = options.progress;
  std::vector<std::vector<ReplicationResult>> by_cell(cells.size());
  run_sweep(runner.study(), spec, cells, run,
            [&](CellResult&& c) { by_cell[c.cell.index] = std::move(c.replications); });
  std::vector<ReplicationResult> results;
  for (auto& part : by_cell) results.insert(results.end(), part.begin(), part.end());
  return results;
}

std::vector<PowerCell> summarize_power(const std::vector<ReplicationResult>& results, double alpha) {
  std::vector<PowerCell> cells;
  std::map<std::pair<int, std::string>, std::size_t> index;
  for (const auto& r : results) {
    const auto key = std::make_pair(r.participants, r.measure);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, cells.size()).first;
      cells.push_back({r.participants, r.measure, 0, 0.0, std::vector<double>(r.pairwise_p.size(), 0.0)});
    }
    PowerCell& c = cells[it->second];
    ++c.replications;
    c.power += r.p < alpha;
    for (std::size_t k = 0; k < r.pairwise_p.size(); ++k) c.pairwise_power[k] += r.pairwise_p[k] < alpha;
  }
  for (auto& c : cells) {
    c.power /= c.replications;
    for (double& x : c.pairwise_power) x /= c.replications;
  }
  return cells;
}

std::vector<std::string> strategy_pairs(const study::Study& st) {
  std::vector<std::string> names;
  for (std::size_t a = 0; a < st.strategies.size(); ++a)
    for (std::size_t b = a + 1; b < st.strategies.size(); ++b)
      names.push_back(std::string(to_string(st.strategies[a])) + " vs " + std::string(to_string(st.strategies[b])));
  return names;
}

std::string replications_csv(const study::Study& st, const std::vector<ReplicationResult>& results) {
  std::string out = "participants,replication,measure,F,p,gg_corrected";
  for (std::size_t k = 0; k < strategy_pairs(st).size(); ++k) out += ",p_bonferroni_" + std::to_string(k + 1);
  out += "\n";
  for (const auto& r : results) {
    out += std::to_string(r.participants) + "," + std::to_string(r.replication + 1) + "," + r.measure + ",";
    study::append_number(out, r.F);
    out += ",";
    study::append_number(out, r.p);
    out += r.corrected ? ",1" : ",0";
    for (double p : r.pairwise_p) {
      out += ",";
      study::append_number(out, p);
    }
    out += "\n";
  }
  return out;
}

std::vector<ReplicationResult> parse_replications(std::string_view csv, const std::string& source) {
  const stats::CsvTable t = stats::parse_csv(csv, source);
  const auto cn = t.column("participants"), cr = t.column("replication"), cm = t.column("measure"), cf = t.column("F"),
             cp = t.column("p"), cg = t.column("gg_corrected");
  std::vector<std::size_t> pairs;
  for (std::size_t k = 1; t.find_column("p_bonferroni_" + std::to_string(k)); ++k) {
    pairs.push_back(*t.find_column("p_bonferroni_" + std::to_string(k)));
  }
  std::vector<ReplicationResult> results;
  for (std::size_t r = 0; r < t.num_rows(); ++r) {
    ReplicationResult x;
    x.participants = static_cast<int>(t.number(r, cn));
    x.replication = static_cast<int>(t.number(r, cr)) - 1;
    x.measure = t.at(r, cm);
    x.F = t.at(r, cf) == "inf" ? HUGE_VAL : t.number(r, cf);
    x.p = t.number(r, cp);
    x.corrected = t.number(r, cg) != 0.0;
    for (std::size_t c : pairs) x.pairwise_p.push_back(t.number(r, c));
    results.push_back(std::move(x));
  }
  return results;
}

std::vector<ReplicationResult> merge_replications(const std::vector<std::vector<ReplicationResult>>& shards,
                                                  const std::vector<int>& participants) {
  std::vector<ReplicationResult> results;
  for (const auto& part : shards) results.insert(results.end(), part.begin(), part.end());
  const auto& measures = power_measures();
  const auto rank = [&](const ReplicationResult& r) {
    return std::make_tuple(std::find(participants.begin(), participants.end(), r.participants) - participants.begin(),
                           r.replication, std::find(measures.begin(), measures.end(), r.measure) - measures.begin());
  };
  std::stable_sort(results.begin(), results.end(), [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
  return results;
}

std::string power_csv(const study::Study& st, const std::vector<PowerCell>& cells) {
  std::string csv = "participants,measure,replications,power";
  for (const auto& name : strategy_pairs(st)) {
    csv += ',';
    csv += stats::csv_field("power " + name + " (Bonferroni)");
  }
  csv += "\n";
  for (const auto& c : cells) {
    csv += std::to_string(c.participants) + "," + c.measure + "," + std::to_string(c.replications) + ",";
    study::append_number(csv, c.power);
    for (double p : c.pairwise_power) {
      csv += ",";
      study::append_number(csv, p);
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace tava::sim
