// `tava calibrate`: fit population/world parameters of a study so that its simulated Table 1 matches a target
// table (simulated method of moments, common random numbers), and check a study out of sample against
// another table's 95 % CIs (docs/population.md).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <variant>

#include "cli.hpp"
#include "progress.hpp"
#include "tava/core/error.hpp"
#include "tava/core/version.hpp"
#include "tava/sim/calibrate.hpp"
#include "tava/study/codebook.hpp"
#include "tava/study/files.hpp"
#include "tava/study/params.hpp"
#include "tava/study/prior_file.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_interrupt(int) {
  g_stop.store(true);
}

// The participant-model options set on top of the study file, through the descriptors of their keys.
void apply_choice(study::Study& st, const std::string& option, const std::string& path, const std::string& value) {
  if (value.empty()) return;
  for (const auto& param : study::study_params()) {
    if (param.path() != path) continue;
    const auto& choice = std::get<study::ChoiceParam>(param.value);
    if (choice.set(st, value)) return;
    std::string names;
    for (const auto& name : choice.names) names += (names.empty() ? "" : ", ") + std::string(name);
    throw InvalidInput(option + ": '" + value + "' is not one of " + names);
  }
  throw Error("calibrate: no descriptor " + path, ExitCode::software);
}
void apply_model(study::Study& st, const std::string& model, const std::string& trust_report) {
  apply_choice(st, "--model", "population.model", model);
  apply_choice(st, "--trust-report", "population.trust_report", trust_report);
}

// The study of the out-of-sample check: `population` (and its world) with the design (prior, name,
// description) of `design`.
study::Study with_design(study::Study population, const study::Study& design) {
  population.prior = design.prior;
  population.name = design.name;
  population.description = design.description;
  return population;
}

nlohmann::json ci_json(const std::vector<sim::CiRow>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : rows) {
    a.push_back({{"measure", r.target.measure},
                 {"strategy", r.target.strategy},
                 {"target_mean", r.target.mean},
                 {"ci", {r.lo, r.hi}},
                 {"sim_mean", r.sim_mean},
                 {"inside", r.inside}});
  }
  return a;
}

void print_validation(const std::vector<sim::ValidationBlock>& blocks, const std::string& source) {
  std::cout << "\nout of sample: " << source << " (inside = simulated mean within the target's 95 % CI)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-14s %-22s %9s %19s", "measure", "strategy", "target", "95 % CI");
  std::cout << line;
  for (const auto& b : blocks) std::cout << (std::snprintf(line, sizeof line, " %20s", b.population.c_str()), line);
  std::cout << '\n';
  for (std::size_t i = 0; i < blocks.front().rows.size(); ++i) {
    const auto& r = blocks.front().rows[i];
    std::snprintf(line, sizeof line, "%-14s %-22s %9.2f %8.2f – %8.2f", r.target.measure.c_str(),
                  r.target.strategy.c_str(), r.target.mean, r.lo, r.hi);
    std::cout << line;
    for (const auto& b : blocks) {
      std::snprintf(line, sizeof line, " %11.2f %-8s", b.rows[i].sim_mean, b.rows[i].inside ? "inside" : "outside");
      std::cout << line;
    }
    std::cout << '\n';
  }
  for (const auto& b : blocks) {
    long inside = 0;
    for (const auto& r : b.rows) inside += r.inside;
    std::cout << b.population << ": " << inside << " of " << b.rows.size() << " rows inside, distance " << b.distance
              << "\n";
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  struct Options {
    std::string study = "exp1", target, fit, participants = "300", seed = "1", threads, max_evaluations = "150", out,
                model, trust_report, validate, study_validate = "exp2", early_participants = "0", bootstrap = "0",
                bootstrap_evaluations = "40", profile = "0", starts = "1";
    std::vector<std::string> bounds;
    bool json = false, no_se = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "calibrate",
      "fit population/world parameters so the simulated Table 1 matches a target table; check out of sample");
  cmd->add_option("--study", opt->study, "exp1, exp2 or a study file (.toml): the design and the starting values")
      ->capture_default_str();
  cmd->add_option("--target", opt->target, "target table (CSV: measure,strategy,mean,sd,n), e.g. data/table1_exp1.csv");
  cmd->add_option(
      "--fit", opt->fit, "parameters to fit by study-file path, comma-separated (" + [] {
        std::string s;
        for (const auto& n : sim::calibration_parameters()) s += (s.empty() ? "" : ", ") + n;
        return s;
      }() + ")");
  cmd->add_option("--bounds", opt->bounds, "path=lo:hi, overrides a parameter's default search bounds (repeatable)");
  cmd->add_option("--model", opt->model, "participant model on top of the study: disuse or own-judgement");
  cmd->add_option("--trust-report", opt->trust_report, "trust report on top of the study: model or authors");
  cmd->add_option("--participants", opt->participants, "simulated participants per evaluation")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "root seed, the same in every evaluation (common random numbers)")
      ->capture_default_str();
  cmd->add_option("--threads", opt->threads, "worker threads (default: all cores); does not change the output");
  cmd->add_option("--max-evaluations", opt->max_evaluations, "evaluations of the optimiser")->capture_default_str();
  cmd->add_option("--early-participants", opt->early_participants,
                  "simulate only this many (the first of the same) in the first 2/3 of the evaluations; 0: off")
      ->capture_default_str();
  cmd->add_option("--starts", opt->starts,
                  "multi-start: the first stage from the study's values and this many − 1 seeded points in the bounds")
      ->capture_default_str();
  cmd->add_flag("--no-se", opt->no_se, "skip the standard errors (the curvature costs 2k² + 1 evaluations)");
  cmd->add_option("--bootstrap", opt->bootstrap,
                  "SE from this many parametric-bootstrap refits (redrawn targets, another seed) instead of the "
                  "curvature; 0: the curvature")
      ->capture_default_str();
  cmd->add_option("--bootstrap-evaluations", opt->bootstrap_evaluations, "evaluations per bootstrap refit")
      ->capture_default_str();
  cmd->add_option("--profile", opt->profile,
                  "the distance along each parameter's bounds at this many points (fit.html, profiles.csv); 0: off")
      ->capture_default_str();
  cmd->add_option("--validate", opt->validate, "target table to check the (fitted) population against out of sample");
  cmd->add_option("--study-validate", opt->study_validate, "the design of the out-of-sample check (its prior)")
      ->capture_default_str();
  cmd->add_option("--out", opt->out,
                  "output folder: fitted_study.toml, fit.csv, parameters.csv, fit.html, validation.csv, "
                  "validation_study.toml");
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    if (opt->out.empty()) throw InvalidInput("--out: required (the folder for fitted_study.toml and the fit report)");
    if (opt->fit.empty() && opt->validate.empty()) throw InvalidInput("--fit: required (or --validate alone)");
    if (!opt->fit.empty() && opt->target.empty()) throw InvalidInput("--target: required with --fit");
    const study::Study base = study::load_study(opt->study);
    study::Study start = base;
    apply_model(start, opt->model, opt->trust_report);
    start.validate();

    sim::CalibrateOptions o;
    o.participants = static_cast<int>(parse_integer("--participants", opt->participants, 2, 10000000));
    o.seed = static_cast<std::uint64_t>(parse_integer("--seed", opt->seed, 0, 9007199254740991L));
    o.threads = parse_threads(opt->threads);
    o.max_evaluations = static_cast<int>(parse_integer("--max-evaluations", opt->max_evaluations, 1, 1000000));
    o.standard_errors = !opt->no_se;
    o.early_participants =
        static_cast<int>(parse_integer("--early-participants", opt->early_participants, 0, 10000000));
    o.bootstrap = static_cast<int>(parse_integer("--bootstrap", opt->bootstrap, 0, 10000));
    o.bootstrap_evaluations =
        static_cast<int>(parse_integer("--bootstrap-evaluations", opt->bootstrap_evaluations, 1, 1000000));
    o.profile_points = static_cast<int>(parse_integer("--profile", opt->profile, 0, 101));
    o.starts = static_cast<int>(parse_integer("--starts", opt->starts, 1, 100));
    if (o.profile_points == 1 || o.profile_points == 2) {
      throw InvalidInput("--profile: " + opt->profile + " must be 0 (off) or in [3, 101]");
    }
    if (!opt->fit.empty()) {
      for (const auto& name : split(opt->fit, ',')) {
        const Range b = sim::default_bounds(name);
        o.parameters.push_back({name, b.lo, b.hi});
      }
    }
    for (const auto& text : opt->bounds) {
      const auto eq = text.find('=');
      const auto parts = eq == std::string::npos ? std::vector<std::string>{} : split(text.substr(eq + 1), ':');
      if (parts.size() != 2) throw InvalidInput("--bounds: '" + text + "' is not of the form path=lo:hi");
      const std::string name = text.substr(0, eq);
      auto it = std::find_if(o.parameters.begin(), o.parameters.end(), [&](const auto& p) { return p.name == name; });
      if (it == o.parameters.end()) throw InvalidInput("--bounds: '" + name + "' is not a parameter of --fit");
      const Range r = sim::parameter_range(name);
      it->lo = parse_number("--bounds " + name + " lo", parts[0], r.lo, r.hi);
      it->hi = parse_number("--bounds " + name + " hi", parts[1], r.lo, r.hi);
    }

    const fs::path dir(opt->out);
    study::create_folder(dir);
    nlohmann::json doc = {{"study", start.name}, {"seed", o.seed}, {"participants", o.participants}};
    sim::CalibrationResult result;
    study::Study fitted = start;
    const bool fitting = !opt->fit.empty();
    if (fitting) {
      const auto targets = sim::parse_targets(study::read_text_file(opt->target), opt->target);
      std::string skipped;
      long count = 0;
      for (const auto& t : targets) {
        if (t.simulated) continue;
        ++count;
        if (skipped.find(t.measure) == std::string::npos) skipped += (skipped.empty() ? "" : ", ") + t.measure;
      }
      if (count > 0) {
        std::cerr << "note: " << opt->target << ": " << count << " rows of questionnaire measures (" << skipped
                  << ") are not simulated: skipped\n";
      }
      const long k = static_cast<long>(o.parameters.size());
      Progress progress("evaluations");
      o.progress = [&](int evaluation, double) {
        const long se = !o.standard_errors ? 1
                        : o.bootstrap > 0  ? 1L * o.bootstrap * o.bootstrap_evaluations + 1
                                           : 2 * k * k + 2;
        progress.update(evaluation, o.max_evaluations + (o.starts - 1) * std::max(1, (o.max_evaluations - 1) * 2 / 3) +
                                        se + k * o.profile_points);
      };
      g_stop.store(false);
      o.stop = &g_stop;
      const auto previous = std::signal(SIGINT, on_interrupt);
      try {
        result = sim::calibrate(start, targets, o);
      } catch (...) {
        std::signal(SIGINT, previous);
        throw;
      }
      std::signal(SIGINT, previous);
      fitted = result.fitted;
      fitted.name = start.name + "-calibrated";
      fitted.description =
          "calibrated by tava calibrate on " + fs::path(opt->target).filename().string() + " from " + start.name;
      result.fitted = fitted;
      study::write_file_atomic(dir / "fitted_study.toml", study::to_toml(fitted));
      study::write_file_atomic(dir / "fit.csv", sim::fit_csv(result.rows));
      study::write_file_atomic(dir / "parameters.csv", sim::parameters_csv(result));
      if (!result.profiles.empty()) study::write_file_atomic(dir / "profiles.csv", sim::profiles_csv(result));
      nlohmann::json params = nlohmann::json::array();
      for (std::size_t i = 0; i < result.parameters.size(); ++i) {
        const auto& p = result.parameters[i];
        nlohmann::json entry = {
            {"name", p.name}, {"value", result.values[i]}, {"lo", p.lo}, {"hi", p.hi}, {"start", result.start[i]}};
        if (std::isfinite(result.se[i])) entry["se"] = result.se[i];  // absent: not computed or not identified
        params.push_back(entry);
      }
      doc["target"] = opt->target;
      doc["parameters"] = params;
      doc["se_method"] = result.se_method;
      if (!result.profiles.empty()) {
        nlohmann::json profiles = nlohmann::json::array();
        for (const auto& p : result.profiles) {
          profiles.push_back({{"parameter", p.parameter}, {"values", p.values}, {"distances", p.distances}});
        }
        doc["profiles"] = profiles;
      }
      if (!result.starts.empty()) {
        nlohmann::json starts = nlohmann::json::array();
        for (const auto& st : result.starts) starts.push_back({{"values", st.values}, {"distance", st.distance}});
        doc["starts"] = starts;
      }
      doc["distance"] = result.distance;
      doc["start_distance"] = result.start_distance;
      doc["evaluations"] = result.evaluations;
      doc["interrupted"] = result.interrupted;
      doc["fitted_study"] = (dir / "fitted_study.toml").string();
    } else {
      result.fitted = fitted;
    }

    std::vector<sim::ValidationBlock> blocks;
    if (!opt->validate.empty()) {
      const auto targets = sim::parse_targets(study::read_text_file(opt->validate), opt->validate);
      const study::Study design = study::load_study(opt->study_validate);
      std::vector<double> distances;
      const auto check = [&](const study::Study& population, const std::string& label) {
        const study::Study st = with_design(population, design);
        const auto moments = sim::simulate_moments(st, o.participants, o.seed, o.threads);
        blocks.push_back({label, sim::ci_check(targets, moments)});
        distances.push_back(sim::distance(sim::compare(targets, moments)));
      };
      check(base, "default");
      check(fitted, fitting ? "fitted" : "study");
      study::write_file_atomic(dir / "validation.csv", sim::validation_csv(blocks));
      // The population as validated, for `tava power` and `tava simulate` (the design of --study-validate).
      study::Study validated = with_design(fitted, design);
      study::write_file_atomic(dir / "validation_study.toml", study::to_toml(validated));
      doc["validate"] = {{"target", opt->validate}, {"design", design.name}};
      for (std::size_t i = 0; i < blocks.size(); ++i) {
        doc["validate"][blocks[i].population] = ci_json(blocks[i].rows);
        doc["validate"][blocks[i].population + "_distance"] = distances[i];
        blocks[i].distance = distances[i];
      }
    }
    std::vector<study::TableDoc> tables;  // the CSVs this run wrote (datapackage.json)
    if (fitting) {
      tables = {study::fit_codebook(), study::parameters_codebook()};
      if (!result.profiles.empty()) tables.push_back(study::profiles_codebook());
    }
    if (!blocks.empty()) tables.push_back(study::validation_codebook());
    if (!tables.empty()) study::write_datapackage(dir.string(), start.name + "-calibration", tables);
    if (fitting || !blocks.empty()) {
      study::write_file_atomic(dir / "fit.html",
                               sim::fit_html(result, fitting ? opt->target : std::string("-"), blocks,
                                             opt->validate + " (design " + opt->study_validate + ")"));
    }
    study::write_file_atomic(dir / "run.json", nlohmann::json{{"tool", std::string(kToolName)},
                                                              {"kind", "calibrate"},
                                                              {"study", start.name},
                                                              {"target", opt->target},
                                                              {"fit", opt->fit},
                                                              {"seed", o.seed},
                                                              {"participants", o.participants},
                                                              {"max_evaluations", o.max_evaluations},
                                                              {"early_participants", o.early_participants},
                                                              {"bootstrap", o.bootstrap},
                                                              {"profile", o.profile_points},
                                                              {"starts", o.starts},
                                                              {"validate", opt->validate},
                                                              {"study_validate", opt->study_validate}}
                                                       .dump(2) +
                                                   "\n");
    emit(opt->json, doc, [&] {
      if (fitting) {
        std::cout << "calibrated " << start.name << " on " << opt->target << ": distance " << result.distance
                  << " (start " << result.start_distance << ") after " << result.evaluations << " evaluations"
                  << (result.interrupted ? " (interrupted: best so far)" : "") << "\n\n";
        char line[256];
        std::snprintf(line, sizeof line, "%-32s %10s %10s %17s\n", "parameter", "value", "se", "bounds");
        std::cout << line;
        for (std::size_t i = 0; i < result.parameters.size(); ++i) {
          const auto& p = result.parameters[i];
          std::snprintf(line, sizeof line, "%-32s %10.4g %10.3g %8.4g:%-8.4g\n", p.name.c_str(), result.values[i],
                        result.se[i], p.lo, p.hi);
          std::cout << line;
        }
        std::cout << "se: " << result.se_method << "\n\n";
        std::snprintf(line, sizeof line, "%-14s %-22s %17s %17s %7s %7s\n", "measure", "strategy", "target",
                      "simulated", "z mean", "z sd");
        std::cout << line;
        for (const auto& r : result.rows) {
          char t[64], s[64];
          std::snprintf(t, sizeof t, "%.2f ± %.2f", r.target.mean, r.target.sd);
          std::snprintf(s, sizeof s, "%.2f ± %.2f", r.sim_mean, r.sim_sd);
          std::snprintf(line, sizeof line, "%-14s %-22s %17s %17s %7.2f %7.2f\n", r.target.measure.c_str(),
                        r.target.strategy.c_str(), t, s, r.z_mean, r.z_sd);
          std::cout << line;
        }
      }
      if (!blocks.empty()) print_validation(blocks, opt->validate + " with the design of " + opt->study_validate);
      std::cout << "\nwrote " << dir.string() << "/{" << (fitting ? "fitted_study.toml,fit.csv,parameters.csv," : "")
                << (fitting || !blocks.empty() ? "fit.html," : "")
                << (blocks.empty() ? "" : "validation.csv,validation_study.toml,") << "run.json}\n";
    });
    if (result.interrupted) std::cerr << "tava calibrate: interrupted; the best values so far are written\n";
  });
}

}  // namespace tava::cli
