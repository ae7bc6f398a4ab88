#include "tava/sim/power.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>

#include "tava/core/error.hpp"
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
  if (options.replications < 1) throw InvalidInput("--replications: must be at least 1");
  for (int n : options.participants) {
    if (n < 2) throw InvalidInput("--participants: " + std::to_string(n) + " is below 2 (an ANOVA needs 2)");
  }
  const int first = options.first_replication;
  const int last = options.last_replication < 0 ? options.replications : options.last_replication;
  std::vector<std::string> strategies;
  for (Strategy s : runner.study().strategies) strategies.emplace_back(to_string(s));
  if (strategies.size() < 2) throw InvalidInput("power: the study needs at least 2 strategies to compare");

  struct Job {
    int participants, replication;
  };
  std::vector<Job> jobs;
  for (int n : options.participants)
    for (int r = first; r < last; ++r) jobs.push_back({n, r});
  const auto& measures = power_measures();
  std::vector<ReplicationResult> results(jobs.size() * measures.size());

  std::atomic<std::size_t> next{0};
  std::atomic<long> done{0};
  std::exception_ptr failure;
  std::mutex mutex;
  // Workers take jobs in turn; only the calling thread (report = true) calls the progress callback.
  const auto work = [&](bool report) {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      try {
        const Job& job = jobs[j];
        const std::uint64_t seed = Rng::derive(options.seed, {static_cast<std::uint64_t>(job.participants),
                                                              static_cast<std::uint64_t>(job.replication)})
                                       .next();
        std::vector<ParticipantResult> participants;
        for (int i = 0; i < job.participants; ++i) participants.push_back(runner.run_participant(i, seed, false));
        for (std::size_t m = 0; m < measures.size(); ++m) {
          const stats::RmAnovaResult a = stats::rm_anova(wide_measure(participants, measures[m], strategies));
          ReplicationResult& r = results[j * measures.size() + m];
          r.participants = job.participants;
          r.replication = job.replication;
          r.measure = measures[m];
          const stats::ReportedTest test = stats::reported_test(a);
          r.corrected = test.greenhouse_geisser;
          r.p = test.p.value_or(1.0);
          r.F = a.anova.F.value_or(0.0);
          for (const auto& pair : a.pairwise) r.pairwise_p.push_back(pair.p_bonferroni.value_or(1.0));
        }
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
      }
      ++done;
      if (report && options.progress) options.progress(done, static_cast<long>(jobs.size()));
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < std::max(1, options.threads); ++t) pool.emplace_back(work, false);
    work(true);
  }
  if (failure) std::rethrow_exception(failure);
  if (options.progress) options.progress(done, static_cast<long>(jobs.size()));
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
