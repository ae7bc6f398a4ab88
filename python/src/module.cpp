// _tava: the C++ core as a Python module (pybind11), wrapped by the package python/tava (docs/python.md).
// Bindings only: every computation and every range is the libraries'; InvalidInput becomes ValueError.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/core/queries.hpp"
#include "tava/core/session.hpp"
#include "tava/core/version.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/sim/sweep.hpp"
#include "tava/study/agent.hpp"
#include "tava/study/codebook.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/experiment.hpp"
#include "tava/study/prior_file.hpp"
#include "tava/study/study.hpp"

namespace py = pybind11;
using namespace tava;

namespace {

// ---- names of enumerations ---------------------------------------------------------------------------------

BehaviourModel behaviour_named(const std::string& name) {
  const auto model = behaviour_model_from_string(name);
  if (!model) throw InvalidInput("behaviour: '" + name + "' is not one of brd, reverse-psychology, disuse");
  return *model;
}

Strategy strategy_named(const std::string& name) {
  const auto s = strategy_from_string(name);
  if (!s) {
    throw InvalidInput("strategy: '" + name +
                       "' is not one of non-learner, non-adaptive-learner, adaptive-learner, aligned");
  }
  return *s;
}

ModelConfig model_config(double kappa, double gamma, const std::string& behaviour) {
  ModelConfig c;
  c.kappa = kappa;
  c.gamma = gamma;
  c.behaviour = behaviour_named(behaviour);
  c.validate();
  return c;
}

const char* phase_name(Session::Phase phase) {
  switch (phase) {
    case Session::Phase::awaiting_prompt:
      return "awaiting_prompt";
    case Session::Phase::awaiting_response:
      return "awaiting_response";
    case Session::Phase::finished:
      return "finished";
  }
  return "";
}

// ---- records as dicts ----------------------------------------------------------------------------------------

py::dict to_dict(const TrustParams& t) {
  py::dict d;
  d["alpha0"] = t.alpha0, d["beta0"] = t.beta0, d["v_s"] = t.v_s, d["v_f"] = t.v_f;
  return d;
}

py::dict to_dict(const TrustFit& f) {
  py::dict d;
  d["theta"] = to_dict(f.theta);
  d["log_likelihood"] = f.log_likelihood, d["log_posterior"] = f.log_posterior;
  d["projected_gradient_norm"] = f.projected_gradient_norm, d["iterations"] = f.iterations;
  d["converged"] = f.converged;
  return d;
}

py::dict to_dict(const Prompt& p) {
  py::dict d;
  d["site"] = p.site, d["after_scan"] = p.after_scan, d["recommendation"] = p.recommendation;
  d["q"] = p.q, d["trust_estimate"] = p.trust_estimate, d["optimized_weights"] = p.optimized_weights;
  return d;
}

py::dict to_dict(const SiteRecord& r) {
  py::dict d;
  d["site"] = r.site, d["prior_threat"] = r.prior_threat, d["after_scan"] = r.after_scan;
  d["threat"] = r.threat, d["recommendation"] = r.recommendation, d["action"] = r.action;
  d["agreed"] = r.agreed, d["success"] = r.success, d["trust_report"] = r.trust_report;
  d["trust_estimate"] = r.trust_estimate, d["weight_estimate"] = r.weight_estimate;
  d["belief_updated"] = r.belief_updated, d["fit"] = to_dict(r.fit), d["world_spent"] = r.world_spent;
  return d;
}

// The answer of solve(): the MDP's solution and the name of the recommended action.
struct Solution {
  int recommendation = 0;
  std::string action;
  std::vector<double> q;
  double trust = 0.0;
};

py::dict to_dict(const Solution& s) {
  py::dict d;
  d["recommendation"] = s.recommendation, d["action"] = s.action, d["q"] = s.q, d["trust"] = s.trust;
  return d;
}

// ---- the robot's belief over the human's weights, with the model it updates with -----------------------------

struct Belief {
  std::shared_ptr<const Scenario> scenario;
  ModelConfig model;
  std::string prior;
  WeightBelief belief;
};

Belief make_belief(const std::string& prior, double step, double kappa, const std::string& behaviour,
                   double health_cost, double time_cost) {
  auto scenario = std::make_shared<const Scenario>(search_and_threat_with_costs(health_cost, time_cost));
  ModelConfig model = model_config(kappa, ModelConfig{}.gamma, behaviour);
  require_in_range("step", step, model_range::grid_step);
  std::shared_ptr<const WeightGrid> grid;
  try {
    grid = std::make_shared<const WeightGrid>(scenario->num_objectives(), step);
  } catch (const InvalidInput& e) {
    throw InvalidInput("step: " + std::string(e.what()));
  }
  model.grid_step = step;
  WeightBelief b = study::make_prior(prior, *scenario, grid);
  return {scenario, model, prior, std::move(b)};
}

std::vector<double> health_grid(const WeightBelief& b) {
  std::vector<double> out;
  for (std::size_t i = 0; i < b.grid().size(); ++i) out.push_back(b.grid().point(i)[0]);
  return out;
}

// ---- a study's agent: what a Session of a study needs (as the simulator and the server build it) -------------

study::Study study_of(const std::variant<std::string, study::Study>& spec) {
  if (const auto* name = std::get_if<std::string>(&spec)) return study::load_study(*name);
  return std::get<study::Study>(spec);
}

// A Session with its study and the records it produced.
struct PySession {
  std::unique_ptr<const study::Experiment> experiment;
  std::unique_ptr<Session> session;
  std::vector<SiteRecord> records;
};

std::unique_ptr<PySession> make_session(const std::variant<std::string, study::Study>& spec,
                                        const std::string& strategy_name, double initial_trust,
                                        std::optional<int> mission, std::optional<int> sites,
                                        std::optional<std::vector<double>> prior_threats,
                                        std::optional<double> robot_health_weight,
                                        std::optional<std::vector<double>> robot_weights) {
  auto s = std::make_unique<PySession>();
  s->experiment = std::make_unique<const study::Experiment>(study_of(spec));
  const study::Study& st = s->experiment->study();
  const Strategy strategy = strategy_named(strategy_name);
  study::agent_robot_weights(s->experiment->scenario()->num_objectives(), strategy, robot_health_weight,
                             robot_weights);  // checked first: InvalidInput
  std::vector<double> prior;
  const int given = (mission ? 1 : 0) + (sites ? 1 : 0) + (prior_threats ? 1 : 0);
  if (given > 1) throw InvalidInput("mission, sites, prior_threats: give at most one of them");
  if (mission) {
    if (*mission < 1 || *mission > static_cast<int>(st.layout_seeds.size())) {
      throw InvalidInput("mission: " + std::to_string(*mission) + " is outside [1, " +
                         std::to_string(st.layout_seeds.size()) + "] (the study's mission positions)");
    }
    prior = s->experiment->layout(*mission).prior_threat;
  } else if (prior_threats) {
    prior = *prior_threats;
  } else {
    const int n = study::agent_sites(st, sites);
    if (n < 1 || n > layout_range::kMaxSites) {
      throw InvalidInput("sites: " + std::to_string(n) + " is outside [1, " + std::to_string(layout_range::kMaxSites) +
                         "]");
    }
    prior = study::agent_prior_threats(st, n);
  }
  s->session = std::make_unique<Session>(
      study::agent_session_config(*s->experiment, strategy, robot_health_weight, std::move(prior), robot_weights),
      initial_trust);
  return s;
}

// ---- the tables' columns: {table: [(column, kind)]} from libs/study's column tables -------------------------

// kind: "text", "int", "uint" or "float", the column's C++ type (an optional one has its value's kind).
template <class Row>
std::vector<std::pair<std::string, std::string>> column_kinds() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& c : study::columns(Row{})) {
    // Column::Member order; a per-objective column is floats, under the paper's names here (_tables.py reads the
    // columns of other tasks' objectives as floats).
    static constexpr const char* kinds[] = {"text", "int", "uint", "float", "float", "int", "float"};
    static_assert(std::variant_size_v<typename study::Column<Row>::Member> == std::size(kinds));
    if (c.per != study::PerObjective::none) {
      for (const auto& name : study::column_names(c.per, study::Schema{})) out.emplace_back(name, "float");
    } else {
      out.emplace_back(std::string(c.name), kinds[c.member.index()]);
    }
  }
  return out;
}

// ---- simulate: StudyRunner with the GIL released; Ctrl-C is seen between blocks of participants -----------

struct Interrupted {};

// The I-th (1-based) of N slices [first, last) of `total` items: `tava simulate --shard` and `tava sweep --task`.
std::pair<int, int> slice_of(const std::optional<std::pair<int, int>>& shard, int total, const char* option) {
  if (!shard) return {0, total};
  const auto [i, n] = *shard;
  if (n < 1 || n > 1000000)
    throw InvalidInput(std::string(option) + ": N " + std::to_string(n) + " is outside [1, 1000000]");
  if (i < 1 || i > n) {
    throw InvalidInput(std::string(option) + ": I " + std::to_string(i) + " is outside [1, " + std::to_string(n) + "]");
  }
  return {static_cast<int>(static_cast<long long>(i - 1) * total / n),
          static_cast<int>(static_cast<long long>(i) * total / n)};
}

int threads_of(std::optional<int> threads) {
  const int t = threads.value_or(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  if (t < 1 || t > 256) throw InvalidInput("threads: " + std::to_string(t) + " is outside [1, 256]");
  return t;
}

// (sweep.json, study.toml, [cell files]) of a sweep's share, as `tava sweep --task I/N` writes them.
py::tuple sweep_share(const std::variant<std::string, study::Study>& spec, const std::vector<std::string>& vary,
                      const std::vector<int>& participants, int replications, long long seed, double alpha,
                      const std::optional<std::pair<int, int>>& task, std::optional<int> threads) {
  const study::Study st = study_of(spec);
  sim::SweepSpec sweep;
  for (const auto& v : vary) sweep.axes.push_back(sim::parse_axis(v, st));
  for (int n : participants) {
    if (n < 2 || n > 100000) throw InvalidInput("participants: " + std::to_string(n) + " is outside [2, 100000]");
  }
  if (participants.empty()) throw InvalidInput("participants: needs at least one sample size");
  sweep.participants = participants;
  if (replications < 1 || replications > 1000000) {
    throw InvalidInput("replications: " + std::to_string(replications) + " is outside [1, 1000000]");
  }
  sweep.replications = replications;
  if (seed < 0 || seed > 9007199254740991LL) {
    throw InvalidInput("seed: " + std::to_string(seed) + " is outside [0, 9007199254740991]");
  }
  sweep.seed = static_cast<std::uint64_t>(seed);
  if (!(alpha >= 1e-12 && alpha <= 0.5))
    throw InvalidInput("alpha: " + format_value(alpha) + " is outside [1e-12, 0.5]");
  sweep.alpha = alpha;
  const int t = threads_of(threads);
  const auto cells = sim::sweep_cells(sweep);
  const auto [first, last] = slice_of(task, static_cast<int>(cells.size()), "task");
  const std::vector<sim::SweepCell> share(cells.begin() + first, cells.begin() + last);
  std::vector<std::string> files(share.size());
  {
    py::gil_scoped_release release;
    sim::SweepRunOptions run;
    run.threads = t;
    run.progress = [](long, long) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) throw Interrupted{};
    };
    try {
      sim::run_sweep(st, sweep, share, run,
                     [&](sim::CellResult&& c) { files[c.cell.index - first] = sim::cell_json(c); });
    } catch (const Interrupted&) {
      py::gil_scoped_acquire acquire;
      throw py::error_already_set();
    }
  }
  return py::make_tuple(sim::sweep_json(st, sweep).dump(), study::to_toml(st), files);
}

// (sweep.csv, datapackage.json) of every cell of a sweep, from the cell files of its shares.
py::tuple sweep_csv(const std::string& sweep_text, const std::vector<std::string>& cells) {
  const sim::SweepSpec spec = sim::parse_sweep_json(nlohmann::json::parse(sweep_text), "sweep");
  const auto all = sim::sweep_cells(spec);
  std::vector<std::optional<sim::CellResult>> found(all.size());
  for (const auto& text : cells) {
    sim::CellResult c = sim::parse_cell(text, "a share's cell");
    if (c.cell.index >= static_cast<int>(all.size())) throw InvalidInput("shares: a cell of another sweep");
    const int at = c.cell.index;
    found[at] = std::move(c);
  }
  std::vector<sim::CellResult> ordered;
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (!found[i]) {
      throw InvalidInput("shares: cell " + std::to_string(i + 1) + " of " + std::to_string(all.size()) +
                         " is in none of them");
    }
    ordered.push_back(std::move(*found[i]));
  }
  std::vector<std::string> keys;
  for (const auto& a : spec.axes) keys.push_back(a.key);
  return py::make_tuple(sim::sweep_csv(spec, ordered),
                        study::datapackage("sweep", {study::sweep_codebook(keys)}).dump());
}

py::tuple simulate_csv(const std::variant<std::string, study::Study>& spec, long participants, long long seed,
                       std::optional<int> threads, const std::optional<std::pair<int, int>>& shard) {
  if (participants < 1 || participants > 100000000) {
    throw InvalidInput("participants: " + std::to_string(participants) + " is outside [1, 100000000]");
  }
  if (seed < 0 || seed > 9007199254740991LL) {
    throw InvalidInput("seed: " + std::to_string(seed) + " is outside [0, 9007199254740991]");
  }
  const int t = threads_of(threads);
  const auto [first, last] = slice_of(shard, static_cast<int>(participants), "shard");
  study::Study st = study_of(spec);
  std::string missions, trials, toml;
  {
    py::gil_scoped_release release;
    const sim::StudyRunner runner(st);
    const study::Schema schema(st.scenario());
    missions = study::missions_header(schema), trials = study::trials_header(schema);
    sim::RunOptions run;
    run.seed = static_cast<std::uint64_t>(seed);
    run.first = first;
    run.last = last;
    run.threads = t;
    run.progress = [](long, long) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) throw Interrupted{};
    };
    try {
      runner.run(run, [&](sim::ParticipantResult&& r) {
        missions += r.missions_csv;
        trials += r.trials_csv;
      });
    } catch (const Interrupted&) {
      py::gil_scoped_acquire acquire;
      throw py::error_already_set();
    }
    toml = study::to_toml(runner.study());
  }
  return py::make_tuple(missions, trials, toml);
}

}  // namespace

PYBIND11_MODULE(_tava, m) {
  m.doc() = "tava's C++ core (trust-aware value alignment); use the package `tava`, which wraps this module";
  m.attr("__version__") = std::string(kVersion);

  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<StateError> state_error(m, "StateError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInput& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const StateError& e) {
      state_error(e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const Error& e) {
      error(e.what());
    }
  });

  // ---- records ----
  py::class_<TrustParams>(m, "TrustParams", "θ = (α0, β0, v_s, v_f) of the Beta trust dynamics (model.md §3)")
      .def(py::init([](double a, double b, double vs, double vf) {
             return TrustParams{a, b, vs, vf};
           }),
           py::arg("alpha0") = 1.0, py::arg("beta0") = 1.0, py::arg("v_s") = 20.0, py::arg("v_f") = 30.0)
      .def(
          py::init([](const std::vector<double>& v) {
            if (v.size() != 4) {
              throw InvalidInput("theta: " + std::to_string(v.size()) + " values, expected 4: alpha0, beta0, v_s, v_f");
            }
            return TrustParams{v[0], v[1], v[2], v[3]};
          }),
          py::arg("values"), "from (alpha0, beta0, v_s, v_f)")
      .def_readonly("alpha0", &TrustParams::alpha0)
      .def_readonly("beta0", &TrustParams::beta0)
      .def_readonly("v_s", &TrustParams::v_s)
      .def_readonly("v_f", &TrustParams::v_f)
      .def("to_dict", [](const TrustParams& t) { return to_dict(t); })
      .def("__repr__", [](const TrustParams& t) {
        return "TrustParams(alpha0=" + format_value(t.alpha0) + ", beta0=" + format_value(t.beta0) +
               ", v_s=" + format_value(t.v_s) + ", v_f=" + format_value(t.v_f) + ")";
      });

  py::implicitly_convertible<py::tuple, TrustParams>();
  py::implicitly_convertible<py::list, TrustParams>();

  py::class_<TrustFit>(m, "TrustFit", "θ fitted to trust reports, with the fit's diagnostics")
      .def_readonly("theta", &TrustFit::theta)
      .def_readonly("log_likelihood", &TrustFit::log_likelihood)
      .def_readonly("log_posterior", &TrustFit::log_posterior)
      .def_readonly("projected_gradient_norm", &TrustFit::projected_gradient_norm)
      .def_readonly("iterations", &TrustFit::iterations)
      .def_readonly("converged", &TrustFit::converged)
      .def("to_dict", [](const TrustFit& f) { return to_dict(f); })
      .def("__repr__", [](const TrustFit& f) { return "TrustFit(" + py::repr(to_dict(f)).cast<std::string>() + ")"; });

  py::class_<Prompt>(m, "Prompt", "the recommendation for the current site")
      .def_readonly("site", &Prompt::site)
      .def_readonly("after_scan", &Prompt::after_scan)
      .def_readonly("recommendation", &Prompt::recommendation)
      .def_readonly("q", &Prompt::q)
      .def_readonly("trust_estimate", &Prompt::trust_estimate)
      .def_readonly("optimized_weights", &Prompt::optimized_weights)
      .def("to_dict", [](const Prompt& p) { return to_dict(p); })
      .def("__repr__", [](const Prompt& p) { return "Prompt(" + py::repr(to_dict(p)).cast<std::string>() + ")"; });

  py::class_<SiteRecord>(m, "SiteRecord", "what happened at one site (0-based site), after the robot's updates")
      .def_readonly("site", &SiteRecord::site)
      .def_readonly("prior_threat", &SiteRecord::prior_threat)
      .def_readonly("after_scan", &SiteRecord::after_scan)
      .def_readonly("threat", &SiteRecord::threat)
      .def_readonly("recommendation", &SiteRecord::recommendation)
      .def_readonly("action", &SiteRecord::action)
      .def_readonly("agreed", &SiteRecord::agreed)
      .def_readonly("success", &SiteRecord::success)
      .def_readonly("trust_report", &SiteRecord::trust_report)
      .def_readonly("trust_estimate", &SiteRecord::trust_estimate)
      .def_readonly("weight_estimate", &SiteRecord::weight_estimate)
      .def_readonly("belief_updated", &SiteRecord::belief_updated)
      .def_readonly("fit", &SiteRecord::fit)
      .def_readonly("world_spent", &SiteRecord::world_spent)
      .def("to_dict", [](const SiteRecord& r) { return to_dict(r); })
      .def("__repr__",
           [](const SiteRecord& r) { return "SiteRecord(" + py::repr(to_dict(r)).cast<std::string>() + ")"; });

  py::class_<Solution>(m, "Solution", "the trust-aware MDP's recommendation for one site")
      .def_readonly("recommendation", &Solution::recommendation)
      .def_readonly("action", &Solution::action)
      .def_readonly("q", &Solution::q)
      .def_readonly("trust", &Solution::trust)
      .def("to_dict", [](const Solution& s) { return to_dict(s); })
      .def("__repr__", [](const Solution& s) { return "Solution(" + py::repr(to_dict(s)).cast<std::string>() + ")"; });

  // ---- scenario and study ----
  py::class_<Scenario, std::shared_ptr<Scenario>>(m, "Scenario", "objectives × actions with their cost tables")
      .def(py::init([](double h, double c) { return std::make_shared<Scenario>(search_and_threat_with_costs(h, c)); }),
           py::arg("health_cost") = 10.0, py::arg("time_cost") = 10.0,
           "the paper's search-and-threat scenario with model costs H and C")
      .def_static(
          "from_study",
          [](const std::variant<std::string, study::Study>& spec) {
            return std::make_shared<Scenario>(study_of(spec).scenario());
          },
          py::arg("study"), "the scenario of a preset (exp1, exp2), a study file or a Study")
      .def_property_readonly("name", &Scenario::name)
      .def_property_readonly("actions", &Scenario::actions)
      .def_property_readonly("objectives",
                             [](const Scenario& s) {
                               std::vector<std::string> names;
                               for (const auto& o : s.objectives()) names.push_back(o.name);
                               return names;
                             })
      .def_property_readonly("num_objectives", &Scenario::num_objectives)
      .def_property_readonly("num_actions", &Scenario::num_actions)
      .def(
          "model_cost",
          [](const Scenario& s, int objective, int outcome, int action) {
            if (objective < 0 || objective >= s.num_objectives()) {
              throw InvalidInput("objective: " + std::to_string(objective) + " is outside [0, " +
                                 std::to_string(s.num_objectives() - 1) + "]");
            }
            if (outcome != 0 && outcome != 1)
              throw InvalidInput("outcome: " + std::to_string(outcome) + " must be 0 or 1");
            s.validate_action("action", action);
            return s.model_cost(objective, outcome, action);
          },
          py::arg("objective"), py::arg("outcome"), py::arg("action"))
      .def(
          "expected_rewards",
          [](const Scenario& s, const std::vector<double>& weights, double threat_level) {
            s.validate_weights("weights", weights);
            require_in_range("threat_level", threat_level, query_range::unit);
            std::vector<double> out(static_cast<std::size_t>(s.num_actions()));
            s.expected_rewards(weights, threat_level, out);
            return out;
          },
          py::arg("weights"), py::arg("threat_level"), "E R(a) per action at threat level d (model.md §2)");

  py::class_<study::Study>(m, "Study", "a study: a preset (exp1, exp2) or a TOML study file")
      .def(py::init([](const std::string& spec) { return study::load_study(spec); }), py::arg("spec") = "exp2")
      .def_readonly("name", &study::Study::name)
      .def_readonly("description", &study::Study::description)
      .def_readonly("sites", &study::Study::sites)
      .def_readonly("prior", &study::Study::prior)
      .def_readonly("layout_seeds", &study::Study::layout_seeds)
      .def_property_readonly("strategies",
                             [](const study::Study& s) {
                               std::vector<std::string> names;
                               for (Strategy x : s.strategies) names.emplace_back(to_string(x));
                               return names;
                             })
      .def_property_readonly("missions", &study::Study::missions)
      .def("scenario", [](const study::Study& s) { return std::make_shared<Scenario>(s.scenario()); })
      .def("to_toml", [](const study::Study& s) { return study::to_toml(s); })
      .def("__repr__", [](const study::Study& s) { return "Study('" + s.name + "')"; });

  // ---- the agent ----
  py::class_<PySession>(m, "Session", "the robot's per-site state machine for one mission (model.md §6)")
      .def(py::init(&make_session), py::arg("study") = "exp2", py::arg("strategy") = "adaptive-learner", py::kw_only(),
           py::arg("initial_trust"), py::arg("mission") = py::none(), py::arg("sites") = py::none(),
           py::arg("prior_threats") = py::none(), py::arg("robot_health_weight") = py::none(),
           py::arg("robot_weights") = py::none())
      .def(
          "prompt", [](PySession& s, double after_scan) { return s.session->prompt(after_scan); },
          py::arg("after_scan"), "the recommendation for the current site, given the drone's after-scan threat level")
      .def(
          "submit",
          [](PySession& s, int action, int threat, double trust_report) {
            SiteRecord r = s.session->submit({action, threat, trust_report});
            s.records.push_back(r);
            return r;
          },
          py::arg("action"), py::arg("threat"), py::arg("trust_report"),
          "completes the site: the human's action, the revealed threat (0/1), the trust report in [0, 1]")
      .def_property_readonly("phase", [](const PySession& s) { return phase_name(s.session->phase()); })
      .def_property_readonly("finished", [](const PySession& s) { return s.session->finished(); })
      .def_property_readonly("site", [](const PySession& s) { return s.session->site(); })
      .def_property_readonly("sites", [](const PySession& s) { return s.session->sites(); })
      .def_property_readonly("prior_threats", [](const PySession& s) { return s.session->config().prior_threats; })
      .def_property_readonly("strategy",
                             [](const PySession& s) { return std::string(to_string(s.session->config().strategy)); })
      .def_property_readonly("study", [](const PySession& s) { return s.experiment->study(); })
      .def_property_readonly("successes", [](const PySession& s) { return s.session->successes(); })
      .def_property_readonly("failures", [](const PySession& s) { return s.session->failures(); })
      .def_property_readonly("trust_fit", [](const PySession& s) { return s.session->trust_fit(); })
      .def_property_readonly("trust_estimate", [](const PySession& s) { return s.session->current_trust_estimate(); })
      .def_property_readonly("robot_weights", [](const PySession& s) { return s.session->robot_weights(); })
      .def_property_readonly("weight_estimate", [](const PySession& s) { return s.session->belief().mean(); })
      .def_property_readonly("records", [](const PySession& s) { return s.records; })
      .def(
          "summary",
          [](const PySession& s, double preference_health) {
            require_in_range("preference_health", preference_health, query_range::unit);
            const MissionSummary sum = summarize(*s.experiment->scenario(), s.records,
                                                 std::vector<double>{preference_health, 1.0 - preference_health});
            py::dict d;
            d["average_trust"] = sum.average_trust, d["end_trust"] = sum.end_trust, d["agreements"] = sum.agreements;
            d["world_spent"] = sum.world_spent, d["performance"] = sum.performance;
            return d;
          },
          py::arg("preference_health"), "the mission's measures (model.md §7) of the sites submitted so far");

  m.def(
      "solve",
      [](double after_scan, const TrustParams& theta, int sites_left, double prior_threat, double robot_health_weight,
         std::optional<double> model_health_weight, int successes, int failures, double kappa, double gamma,
         double health_cost, double time_cost, const std::string& behaviour) {
        const Scenario scenario = search_and_threat_with_costs(health_cost, time_cost);
        SiteQuery q;
        q.sites_left = sites_left, q.after_scan = after_scan, q.prior_threat = prior_threat;
        q.robot_health_weight = robot_health_weight, q.model_health_weight = model_health_weight;
        q.theta = theta, q.successes = successes, q.failures = failures;
        const MdpSolution sol = solve_site(scenario, model_config(kappa, gamma, behaviour), q);
        return Solution{sol.recommendation, scenario.actions()[static_cast<std::size_t>(sol.recommendation)], sol.q,
                        sol.trust};
      },
      py::arg("after_scan"), py::arg("theta"), py::arg("sites_left") = 40, py::arg("prior_threat") = 0.575,
      py::arg("robot_health_weight") = 0.5, py::arg("model_health_weight") = py::none(), py::arg("successes") = 0,
      py::arg("failures") = 0, py::arg("kappa") = 0.2, py::arg("gamma") = 0.9, py::arg("health_cost") = 10.0,
      py::arg("time_cost") = 10.0, py::arg("behaviour") = "brd",
      "the recommendation for one site: the trust-aware MDP over the K remaining sites (`tava solve`)");

  py::class_<Belief>(m, "WeightBelief", "the IRL posterior over the human's health weight on a grid (model.md §6)")
      .def(py::init(&make_belief), py::arg("prior") = "uniform", py::arg("step") = 0.05, py::arg("kappa") = 0.2,
           py::arg("behaviour") = "brd", py::arg("health_cost") = 10.0, py::arg("time_cost") = 10.0)
      .def(
          "update",
          [](Belief& b, int recommendation, int action, double trust, double after_scan) {
            return observe_choice(b.belief, *b.scenario, b.model, {recommendation, action, trust, after_scan},
                                  "observation");
          },
          py::arg("recommendation"), py::arg("action"), py::arg("trust"), py::arg("after_scan"),
          "paper eq. 7; the trust is clipped like a trust report. False: impossible under every weight (unchanged)")
      .def_property_readonly("grid", [](const Belief& b) { return health_grid(b.belief); })
      .def_property_readonly("probabilities",
                             [](const Belief& b) {
                               return std::vector<double>(b.belief.probabilities().begin(),
                                                          b.belief.probabilities().end());
                             })
      .def_property_readonly("mean", [](const Belief& b) { return b.belief.mean(); })
      .def_property_readonly("posterior_mean", [](const Belief& b) { return b.belief.mean()[0]; })
      .def_property_readonly("prior", [](const Belief& b) { return b.prior; })
      .def_property_readonly("step", [](const Belief& b) { return b.belief.grid().step(); })
      .def("to_dict", [](const Belief& b) {
        py::dict d;
        d["posterior_mean"] = b.belief.mean()[0], d["posterior_mean_weights"] = b.belief.mean();
        d["grid"] = health_grid(b.belief);
        d["posterior"] = std::vector<double>(b.belief.probabilities().begin(), b.belief.probabilities().end());
        return d;
      });

  m.def(
      "fit_trust",
      [](double initial, const std::vector<std::pair<int, double>>& reports, const std::string& estimation) {
        TrustFitOptions options;
        if (estimation == "map") {
          options.estimation = TrustEstimation::maximum_a_posteriori;
          options.prior = fit_population_prior(
              study::load_trust_population(study::Population{}, options.bounds).members, options.bounds);
        } else if (estimation != "mle") {
          throw InvalidInput("estimation: '" + estimation + "' is not 'mle' or 'map'");
        }
        std::vector<TrustReport> rs;
        for (const auto& [p, t] : reports) rs.push_back({p, t});
        return fit_trust_reports(options, initial, rs).fit;
      },
      py::arg("initial"), py::arg("reports") = std::vector<std::pair<int, double>>{}, py::arg("estimation") = "mle",
      "θ fitted to the pre-mission report and (performance, trust) per site (`tava fit-trust`)");

  m.def("_sweep_share", &sweep_share, py::arg("study"), py::arg("vary"), py::arg("participants"),
        py::arg("replications"), py::arg("seed"), py::arg("alpha"), py::arg("task") = py::none(),
        py::arg("threads") = py::none(),
        "(sweep.json, study.toml, [cell files]) of `tava sweep --task I/N`; the GIL is released while it runs");
  m.def("_sweep_csv", &sweep_csv, py::arg("sweep"), py::arg("cells"),
        "(sweep.csv, datapackage.json) of a sweep from the cell files of all its shares");
  m.def("_simulate_csv", &simulate_csv, py::arg("study"), py::arg("participants"), py::arg("seed"),
        py::arg("threads") = py::none(), py::arg("shard") = py::none(),
        "(missions.csv, trials.csv, study.toml) as `tava simulate` writes them; the GIL is released while it runs");
  m.def("_headers", [] { return py::make_tuple(study::missions_header(), study::trials_header()); });
  m.def(
      "_columns",
      [] {
        py::dict d;
        d["missions"] = column_kinds<study::MissionRow>();
        d["trials"] = column_kinds<study::TrialRow>();
        d["questionnaires"] = column_kinds<study::QuestionnaireRow>();
        d["participants"] = column_kinds<study::ParticipantRow>();
        d["events"] = column_kinds<study::EventRow>();
        return d;
      },
      "{table: [(column, kind)]}: the columns of missions.csv, trials.csv, questionnaires.csv, participants.csv, "
      "events.csv in file order, kind "
      "'text', 'int', 'uint' or 'float' (libs/study/dataset.hpp)");
}
