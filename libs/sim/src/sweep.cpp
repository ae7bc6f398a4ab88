#include "tava/sim/sweep.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <thread>

#include "tava/core/error.hpp"
#include "tava/stats/csv.hpp"
#include "tava/stats/table.hpp"
#include "tava/study/params.hpp"

namespace tava::sim {

namespace {

bool numeric(const study::Param& p) {
  return std::holds_alternative<study::NumberParam>(p.value) || std::holds_alternative<study::IntegerParam>(p.value) ||
         std::holds_alternative<study::DistributionParam>(p.value);
}

const study::Param& sweep_param(const std::string& key) {
  for (const auto& p : study::study_params())
    if (p.path() == key && numeric(p)) return p;
  std::string names;
  for (const auto& k : sweep_keys()) names += (names.empty() ? "" : ", ") + k;
  throw InvalidInput("--vary: '" + key + "' is not a numeric key of the study file (" + names + ")");
}

Range accepted(const study::Param& p) {
  if (const auto* n = std::get_if<study::NumberParam>(&p.value)) return n->range;
  if (const auto* i = std::get_if<study::IntegerParam>(&p.value))
    return {static_cast<double>(i->lo), static_cast<double>(i->hi)};
  return std::get<study::DistributionParam>(p.value).values;
}

std::string range_text(Range r) {
  return "[" + format_value(r.lo) + ", " + format_value(r.hi) + "]";
}

// Sets the key (a distribution by its mean: a beta keeps its concentration, anything else becomes a constant).
void set_value(study::Study& s, const study::Param& p, double v) {
  if (const auto* n = std::get_if<study::NumberParam>(&p.value)) {
    n->ref(s) = v;
  } else if (const auto* i = std::get_if<study::IntegerParam>(&p.value)) {
    i->ref(s) = static_cast<int>(v);
  } else {
    auto& d = std::get<study::DistributionParam>(p.value).ref(s);
    d = d.kind == study::Distribution::Kind::beta ? study::Distribution::beta(v, d.b)
                                                  : study::Distribution::constant(v);
  }
}

double parse_value(const std::string& key, const std::string& text, const study::Param& p) {
  const auto v = stats::parse_double(text);
  const Range r = accepted(p);
  if (!v) throw InvalidInput("--vary " + key + ": '" + text + "' is not a number in " + range_text(r));
  if (*v < r.lo || *v > r.hi) {
    throw InvalidInput("--vary " + key + ": " + text + " is outside " + range_text(r));
  }
  if (std::holds_alternative<study::IntegerParam>(p.value) && *v != std::floor(*v)) {
    throw InvalidInput("--vary " + key + ": " + text + " is not an integer in " + range_text(r));
  }
  return *v == 0.0 ? 0.0 : *v;
}

std::vector<std::string> split_on(const std::string& text, char c) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t at; (at = text.find(c, start)) != std::string::npos; start = at + 1)
    parts.push_back(text.substr(start, at - start));
  parts.push_back(text.substr(start));
  return parts;
}

struct Welford {
  long n = 0;
  double mean = 0.0, m2 = 0.0;
  void add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d * (x - mean);
  }
  void merge(const Welford& o) {  // Chan et al.
    if (o.n == 0) return;
    const long total = n + o.n;
    const double d = o.mean - mean;
    mean += d * static_cast<double>(o.n) / static_cast<double>(total);
    m2 += o.m2 + d * d * static_cast<double>(n) * static_cast<double>(o.n) / static_cast<double>(total);
    n = total;
  }
};

std::vector<std::string> strategy_names(const study::Study& s) {
  std::vector<std::string> names;
  for (Strategy st : s.strategies) names.emplace_back(to_string(st));
  return names;
}

}  // namespace

std::vector<std::string> sweep_keys() {
  std::vector<std::string> keys;
  for (const auto& p : study::study_params())
    if (numeric(p)) keys.push_back(p.path());
  return keys;
}

SweepAxis parse_axis(std::string_view text_view, const study::Study& base) {
  const std::string text(text_view);
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    throw InvalidInput("--vary: '" + text + "' is not KEY=V1,V2,… or KEY=LO:HI:N");
  }
  SweepAxis axis;
  axis.key = text.substr(0, eq);
  const study::Param& param = sweep_param(axis.key);
  if (const std::string why = study::unused_reason(param, base); !why.empty()) {
    throw InvalidInput("--vary " + axis.key + ": " + why);
  }
  const std::string values = text.substr(eq + 1);
  if (values.find(':') != std::string::npos) {
    const auto parts = split_on(values, ':');
    if (parts.size() != 3) throw InvalidInput("--vary " + axis.key + ": '" + values + "' is not LO:HI:N");
    const double lo = parse_value(axis.key, parts[0], param), hi = parse_value(axis.key, parts[1], param);
    const auto count = stats::parse_double(parts[2]);
    if (!count || *count != std::floor(*count) || *count < 2 || *count > 1000) {
      throw InvalidInput("--vary " + axis.key + ": N '" + parts[2] + "' is not an integer in [2, 1000]");
    }
    if (hi <= lo) throw InvalidInput("--vary " + axis.key + ": HI " + parts[1] + " is not above LO " + parts[0]);
    const int n = static_cast<int>(*count);
    for (int i = 0; i < n; ++i) {
      double v = i + 1 == n ? hi : lo + (hi - lo) * i / (n - 1);
      char rounded[32];  // 10 significant digits, as the CSVs: 0.85, not 0.8500000000000001
      std::snprintf(rounded, sizeof rounded, "%.10g", v);
      v = std::strtod(rounded, nullptr);
      if (std::holds_alternative<study::IntegerParam>(param.value)) {
        v = std::round(v);
        if (!axis.values.empty() && axis.values.back() == v) continue;
      }
      axis.values.push_back(v);
    }
  } else {
    for (const auto& part : split_on(values, ',')) {
      const double v = parse_value(axis.key, part, param);
      if (std::find(axis.values.begin(), axis.values.end(), v) != axis.values.end()) {
        throw InvalidInput("--vary " + axis.key + ": " + part + " is given twice");
      }
      axis.values.push_back(v);
    }
  }
  for (double v : axis.values) {  // the whole study must stay valid (e.g. a beta's mean inside (0, 1))
    study::Study probe = base;
    set_value(probe, param, v);
    try {
      probe.validate();
    } catch (const InvalidInput& e) {
      throw InvalidInput("--vary " + axis.key + "=" + format_value(v) + ": " + e.what());
    }
  }
  return axis;
}

std::vector<SweepCell> sweep_cells(const SweepSpec& spec) {
  std::vector<SweepCell> cells;
  std::vector<std::size_t> at(spec.axes.size(), 0);
  for (const auto& a : spec.axes)
    if (a.values.empty()) return cells;
  for (;;) {
    std::vector<double> values;
    for (std::size_t k = 0; k < spec.axes.size(); ++k) values.push_back(spec.axes[k].values[at[k]]);
    for (int n : spec.participants) cells.push_back({static_cast<int>(cells.size()), values, n});
    std::size_t k = spec.axes.size();
    while (k > 0 && ++at[k - 1] == spec.axes[k - 1].values.size()) at[--k] = 0;
    if (k == 0) break;
  }
  return cells;
}

study::Study cell_study(const study::Study& base, const SweepSpec& spec, const SweepCell& cell) {
  study::Study s = base;
  for (std::size_t k = 0; k < spec.axes.size(); ++k) set_value(s, sweep_param(spec.axes[k].key), cell.values[k]);
  s.validate();
  return s;
}

std::uint64_t cell_seed(const SweepSpec& spec, const SweepCell& cell) {
  std::uint64_t root = spec.seed;
  for (std::size_t k = 0; k < spec.axes.size(); ++k) {
    const double v = cell.values[k] == 0.0 ? 0.0 : cell.values[k];
    root = Rng::derive(root, {static_cast<std::uint64_t>(k), std::bit_cast<std::uint64_t>(v)}).next();
  }
  return root;
}

void run_sweep(const study::Study& base, const SweepSpec& spec, const std::vector<SweepCell>& cells,
               const SweepRunOptions& options, const std::function<void(CellResult&&)>& finished) {
  if (spec.replications < 1) throw InvalidInput("--replications: must be at least 1");
  for (const auto& cell : cells) {
    if (cell.participants < 2) {
      throw InvalidInput("--participants: " + std::to_string(cell.participants) + " is below 2 (an ANOVA needs 2)");
    }
  }
  if (base.strategies.size() < 2) throw InvalidInput("power: the study needs at least 2 strategies to compare");
  const int first = options.first_replication;
  const int last = options.last_replication < 0 ? spec.replications : options.last_replication;
  const int per_cell = std::max(0, last - first);
  const auto& measures = power_measures();
  const std::vector<std::string> strategies = strategy_names(base);
  const std::size_t slots = strategies.size() * measures.size();

  // Per cell: its runner (made by the first job that needs it) and its replications' results and moments.
  struct State {
    std::once_flag made;
    std::unique_ptr<StudyRunner> runner;
    std::uint64_t seed = 0;
    std::vector<ReplicationResult> results;
    std::vector<std::vector<Welford>> moments;  // per replication, per (strategy, measure)
    std::atomic<int> remaining{0};
  };
  std::vector<std::unique_ptr<State>> states;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    states.push_back(std::make_unique<State>());
    states.back()->remaining = per_cell;
  }
  const long total = static_cast<long>(cells.size()) * per_cell;
  std::atomic<long> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr failure;
  std::mutex mutex;
  const auto stopped = [&] { return failed.load() || (options.stop != nullptr && options.stop->load()); };

  const auto run_job = [&](long j) {
    const std::size_t c = static_cast<std::size_t>(j / per_cell);
    const int r = first + static_cast<int>(j % per_cell);
    const SweepCell& cell = cells[c];
    State& state = *states[c];
    std::call_once(state.made, [&] {
      state.runner = std::make_unique<StudyRunner>(cell_study(base, spec, cell));
      state.seed = cell_seed(spec, cell);
      state.results.resize(static_cast<std::size_t>(per_cell) * measures.size());
      state.moments.assign(per_cell, std::vector<Welford>(slots));
    });
    const std::uint64_t seed =
        Rng::derive(state.seed, {static_cast<std::uint64_t>(cell.participants), static_cast<std::uint64_t>(r)}).next();
    std::vector<ParticipantResult> participants;
    for (int i = 0; i < cell.participants; ++i) participants.push_back(state.runner->run_participant(i, seed, false));
    const std::size_t slice = static_cast<std::size_t>(r - first);
    for (std::size_t m = 0; m < measures.size(); ++m) {
      const stats::WideData data = wide_measure(participants, measures[m], strategies);
      for (std::size_t p = 0; p < data.participants.size(); ++p)
        for (std::size_t s = 0; s < strategies.size(); ++s)
          state.moments[slice][s * measures.size() + m].add(data.values[p * strategies.size() + s]);
      const stats::RmAnovaResult a = stats::rm_anova(data);
      ReplicationResult& out = state.results[slice * measures.size() + m];
      out.participants = cell.participants;
      out.replication = r;
      out.measure = measures[m];
      const stats::ReportedTest test = stats::reported_test(a);
      out.corrected = test.greenhouse_geisser;
      out.p = test.p.value_or(1.0);
      out.F = a.anova.F.value_or(0.0);
      for (const auto& pair : a.pairwise) out.pairwise_p.push_back(pair.p_bonferroni.value_or(1.0));
    }
    if (state.remaining.fetch_sub(1) != 1) return;
    CellResult result;
    result.cell = cell;
    result.replications = std::move(state.results);
    for (std::size_t s = 0; s < strategies.size(); ++s) {
      for (std::size_t m = 0; m < measures.size(); ++m) {
        Welford w;
        for (const auto& rep : state.moments) w.merge(rep[s * measures.size() + m]);
        const double sd = w.n > 1 ? std::sqrt(w.m2 / static_cast<double>(w.n - 1)) : 0.0;
        result.moments.push_back({strategies[s], measures[m], w.n, w.mean, sd});
      }
    }
    state.moments.clear();
    state.runner.reset();
    std::lock_guard lock(mutex);
    finished(std::move(result));
  };
  // Workers take jobs (cell, replication) in cell order; only the calling thread reports progress.
  const auto work = [&](bool report) {
    for (long j = next++; j < total && !stopped(); j = next++) {
      try {
        run_job(j);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
      ++done;
      if (report && options.progress) options.progress(done, total);
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < std::max(1, options.threads); ++t) pool.emplace_back(work, false);
    work(true);
  }
  if (failure) std::rethrow_exception(failure);
  if (options.progress) options.progress(done, total);
}

std::string cell_file_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "cell-%06d.json", index + 1);
  return name;
}

std::string cell_json(const CellResult& c) {
  nlohmann::json reps = nlohmann::json::array(), moments = nlohmann::json::array();
  for (const auto& r : c.replications) {
    reps.push_back({{"replication", r.replication + 1},
                    {"measure", r.measure},
                    {"F", std::isinf(r.F) ? nlohmann::json(nullptr) : nlohmann::json(r.F)},
                    {"p", r.p},
                    {"gg_corrected", r.corrected},
                    {"p_bonferroni", r.pairwise_p}});
  }
  for (const auto& m : c.moments) {
    moments.push_back({{"strategy", m.strategy}, {"measure", m.measure}, {"n", m.n}, {"mean", m.mean}, {"sd", m.sd}});
  }
  return nlohmann::json{{"cell", c.cell.index + 1},
                        {"values", c.cell.values},
                        {"participants", c.cell.participants},
                        {"replications", reps},
                        {"moments", moments}}
             .dump() +
         "\n";
}

CellResult parse_cell(std::string_view text, const std::string& source) {
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    CellResult c;
    c.cell.index = doc.at("cell").get<int>() - 1;
    c.cell.values = doc.at("values").get<std::vector<double>>();
    c.cell.participants = doc.at("participants").get<int>();
    for (const auto& r : doc.at("replications")) {
      ReplicationResult x;
      x.participants = c.cell.participants;
      x.replication = r.at("replication").get<int>() - 1;
      x.measure = r.at("measure").get<std::string>();
      x.F = r.at("F").is_null() ? HUGE_VAL : r.at("F").get<double>();
      x.p = r.at("p").get<double>();
      x.corrected = r.at("gg_corrected").get<bool>();
      x.pairwise_p = r.at("p_bonferroni").get<std::vector<double>>();
      c.replications.push_back(std::move(x));
    }
    for (const auto& m : doc.at("moments")) {
      c.moments.push_back({m.at("strategy").get<std::string>(), m.at("measure").get<std::string>(),
                           m.at("n").get<long>(), m.at("mean").get<double>(), m.at("sd").get<double>()});
    }
    if (c.cell.index < 0) throw InvalidInput(source + ": \"cell\" must be at least 1");
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(source + ": not a sweep cell file (" + e.what() + ")");
  }
}

nlohmann::json sweep_json(const study::Study& base, const SweepSpec& spec) {
  nlohmann::json axes = nlohmann::json::array();
  for (const auto& a : spec.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  return {{"kind", "sweep"},
          {"study", base.name},
          {"vary", axes},
          {"participants", spec.participants},
          {"replications", spec.replications},
          {"seed", spec.seed},
          {"alpha", spec.alpha},
          {"cells", sweep_cells(spec).size()}};
}

SweepSpec parse_sweep_json(const nlohmann::json& doc, const std::string& source) {
  try {
    SweepSpec spec;
    for (const auto& a : doc.at("vary")) {
      spec.axes.push_back({a.at("key").get<std::string>(), a.at("values").get<std::vector<double>>()});
      sweep_param(spec.axes.back().key);
    }
    spec.participants = doc.at("participants").get<std::vector<int>>();
    spec.replications = doc.at("replications").get<int>();
    spec.seed = doc.at("seed").get<std::uint64_t>();
    spec.alpha = doc.at("alpha").get<double>();
    return spec;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(source + ": not a sweep description (" + e.what() + ")");
  } catch (const InvalidInput& e) {
    throw InvalidInput(source + ": " + e.what());
  }
}

namespace {
// The median p and the share significant per measure of one cell, in power_measures() order.
std::vector<std::pair<double, double>> measure_tests(const CellResult& c, double alpha) {
  std::vector<std::pair<double, double>> out;
  for (const auto& measure : power_measures()) {
    std::vector<double> ps;
    for (const auto& r : c.replications)
      if (r.measure == measure) ps.push_back(r.p);
    std::sort(ps.begin(), ps.end());
    const std::size_t n = ps.size();
    const double median = n == 0 ? 1.0 : n % 2 == 1 ? ps[n / 2] : 0.5 * (ps[n / 2 - 1] + ps[n / 2]);
    const double share =
        n == 0 ? 0.0
               : static_cast<double>(std::count_if(ps.begin(), ps.end(), [&](double p) { return p < alpha; })) /
                     static_cast<double>(n);
    out.emplace_back(median, share);
  }
  return out;
}
}  // namespace

std::string sweep_csv(const SweepSpec& spec, const std::vector<CellResult>& cells) {
  std::string csv = "cell";
  for (const auto& a : spec.axes) {
    csv += ',';
    csv += stats::csv_field(a.key);
  }
  csv += ",participants,replications,measure,strategy,n,mean,sd,p_median,power\n";
  const auto& measures = power_measures();
  for (const auto& c : cells) {
    const auto tests = measure_tests(c, spec.alpha);
    std::string head = std::to_string(c.cell.index + 1);
    for (double v : c.cell.values) {
      head += ",";
      study::append_number(head, v);
    }
    head += ',';
    head += std::to_string(c.cell.participants);
    head += ',';
    head += std::to_string(c.replications.size() / std::max<std::size_t>(1, measures.size()));
    for (std::size_t m = 0; m < measures.size(); ++m) {
      for (const auto& mo : c.moments) {
        if (mo.measure != measures[m]) continue;
        csv += head;
        csv += ',';
        csv += measures[m];
        csv += ',';
        csv += stats::csv_field(mo.strategy);
        csv += ',';
        csv += std::to_string(mo.n);
        csv += ',';
        study::append_number(csv, mo.mean);
        csv += ",";
        study::append_number(csv, mo.sd);
        csv += ",";
        study::append_number(csv, tests[m].first);
        csv += ",";
        study::append_number(csv, tests[m].second);
        csv += "\n";
      }
    }
  }
  return csv;
}

std::string sweep_html(const study::Study& base, const SweepSpec& spec, const std::vector<CellResult>& cells) {
  using stats::html_escape;
  const auto number = [](double v) {
    std::string s;
    study::append_number(s, v);
    return s;
  };
  std::string h =
      "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Sweep: " + html_escape(base.name) +
      "</title>\n<style>body{font:14px system-ui,sans-serif;margin:2em}table{border-collapse:collapse;margin:0 0 "
      "2em}th,td{border:1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f4f4f4}</style></head>"
      "<body>\n<h1>Sweep</h1>\n<p>Study <code>" +
      html_escape(base.name) + "</code> · " + std::to_string(cells.size()) + " cells × " +
      std::to_string(spec.replications) + " replications · seed " + std::to_string(spec.seed) + " · α " +
      number(spec.alpha) +
      ". Each cell: the share of replications whose rm-ANOVA over the strategies rejected at α (power); "
      "darker is higher.</p>\n";
  const auto& measures = power_measures();
  const std::size_t sizes = spec.participants.size();
  for (std::size_t m = 0; m < measures.size(); ++m) {
    h += "<h2>" + html_escape(measures[m]) + "</h2>\n<table><tr>";
    for (const auto& a : spec.axes) h += "<th>" + html_escape(a.key) + "</th>";
    for (int n : spec.participants) h += "<th>N = " + std::to_string(n) + "</th>";
    h += "</tr>\n";
    for (std::size_t row = 0; row * sizes < cells.size(); ++row) {
      h += "<tr>";
      for (double v : cells[row * sizes].cell.values) h += "<th>" + number(v) + "</th>";
      for (std::size_t k = 0; k < sizes && row * sizes + k < cells.size(); ++k) {
        const double power = measure_tests(cells[row * sizes + k], spec.alpha)[m].second;
        const int light = static_cast<int>(std::lround(97 - 55 * power));
        char cell[160];
        std::snprintf(cell, sizeof cell, "<td style=\"background:hsl(215,70%%,%d%%);color:%s\">%.2f</td>", light,
                      power > 0.6 ? "#fff" : "#000", power);
        h += cell;
      }
      h += "</tr>\n";
    }
    h += "</table>\n";
  }
  h += "</body></html>\n";
  return h;
}

}  // namespace tava::sim
