// `tava report`: the paper's analysis of a study directory (data.md schema), by libs/report: reads the CSVs,
// builds the report in memory, writes its files (Table 1 in Markdown, LaTeX and CSV, report.md, results.json,
// SVG charts, one offline HTML page; with participants.csv the participants table; the Objectives section, its
// objectives named by the folder's study.toml when there is one) and prints a summary.
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/report/preregistration.hpp"
#include "tava/report/report.hpp"
#include "tava/server/protect.hpp"
#include "tava/stats/csv.hpp"
#include "tava/stats/error.hpp"
#include "tava/study/files.hpp"
#include "tava/study/prior_file.hpp"
#include "tava/study/study.hpp"

namespace tava::cli {

namespace {

namespace fs = std::filesystem;

// missions.csv, and trials.csv / questionnaires.csv / participants.csv when present, from the data folder; the
// objectives of its study.toml (`tava simulate` writes one; an unreadable one is a note: the objectives are then
// named by missions.csv's columns).
report::Tables read_tables(const fs::path& data_dir, std::vector<std::string>& notes) {
  report::Tables tables;
  tables.source = data_dir.string();
  tables.missions = stats::read_csv(data_dir / "missions.csv");
  if (fs::exists(data_dir / "trials.csv")) tables.trials = stats::read_csv(data_dir / "trials.csv");
  if (fs::exists(data_dir / "questionnaires.csv"))
    tables.questionnaires = stats::read_csv(data_dir / "questionnaires.csv");
  if (fs::exists(data_dir / "participants.csv")) tables.participants = stats::read_csv(data_dir / "participants.csv");
  if (fs::exists(data_dir / "study.toml")) {
    try {
      tables.objectives = report::objectives_of(study::load_study((data_dir / "study.toml").string()).task());
    } catch (const InvalidInput& e) {
      notes.push_back(std::string("study.toml not used (objectives named by missions.csv's columns): ") + e.what());
    }
  }
  return tables;
}

}  // namespace

void add_report_command(CLI::App& app) {
  struct Options {
    std::string data, out, plan;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "report",
      "the paper's analysis of a study directory (missions.csv; optional trials.csv, questionnaires.csv, "
      "participants.csv; study.toml names the objectives): Table 1, each objective's outcome and estimated weight, "
      "the participants table (Markdown, LaTeX, CSV), results text, SVG charts and an offline HTML report");
  cmd->add_option("--data", opt->data, "directory holding missions.csv (data.md schema)")->required();
  cmd->add_option("--out", opt->out, "output directory (default: DATA/report)");
  cmd->add_option("--plan", opt->plan,
                  "plan.json of tava preregister: adds a Preregistration section (verdicts, deviations)");
  cmd->add_flag("--json", opt->json, "print a JSON summary (files written and every ANOVA) instead of text");
  cmd->callback([opt] {
    const fs::path data_dir = opt->data;
    const fs::path out_dir = opt->out.empty() ? data_dir / "report" : fs::path(opt->out);
    if (!fs::is_directory(data_dir)) throw InvalidInput("--data: '" + opt->data + "' is not a directory");
    if (!fs::exists(data_dir / "missions.csv")) {
      throw InvalidInput("--data: no missions.csv in '" + opt->data + "' (see data.md for the schema)");
    }
    std::vector<std::string> notes;
    report::Tables tables = read_tables(data_dir, notes);
    if (!opt->plan.empty()) {
      try {
        tables.plan = nlohmann::json::parse(study::read_text_file(opt->plan));
      } catch (const nlohmann::json::exception& e) {
        throw InvalidInput("--plan: " + opt->plan + " is not JSON (" + e.what() + ")");
      }
      // The data's definition hashed as tava preregister hashes it (the stored form).
      if (fs::exists(data_dir / "study.toml"))
        tables.study_sha256 =
            server::sha256_hex(study::to_toml(study::load_study((data_dir / "study.toml").string()), false));
    }
    report::Report rep;
    try {
      rep = report::build_report(tables);
    } catch (const nlohmann::json::exception& e) {
      throw InvalidInput("--plan: " + opt->plan + " is not a plan of tava preregister (" + e.what() + ")");
    }
    const nlohmann::json& check = rep.preregistration;

    study::create_folder(out_dir / "figures");
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : rep.files) {
      study::write_file_atomic(out_dir / f.path, f.content);
      files.push_back(f.path);
    }
    nlohmann::json doc = {
        {"out", out_dir.string()}, {"files", files}, {"results", rep.results}, {"objectives", rep.objectives}};
    if (!notes.empty()) doc["notes"] = notes;
    if (!check.is_null()) doc["preregistration"] = check;
    emit(opt->json, doc, [&] {
      std::cout << "report written to " << out_dir.string() << "/report.html (" << files.size() << " files)\n";
      for (const auto& n : notes) std::cout << "note: " << n << "\n";
      for (const auto& n : rep.notes) std::cout << "note: " << n << "\n";
      if (!check.is_null()) {
        for (const auto& h : check["hypotheses"])
          std::cout << "preregistration: " << h["id"].get<std::string>() << " " << h["verdict"].get<std::string>()
                    << "\n";
        for (const auto& d : check["deviations"])
          std::cout << "deviation from the plan: " << d.get<std::string>() << "\n";
      }
      for (const auto& s : rep.studies) {
        std::cout << "\n" << s.name << " (" << s.participants << " participants)\n";
        if (!s.participants_text.empty()) std::cout << "  participants: " << s.participants_text << "\n";
        for (const auto& m : s.measures) std::cout << "  " << m.label << ": " << m.text << "\n";
        for (const auto& n : s.notes) std::cout << "  note: " << n << "\n";
        if (!s.objectives.empty() || !s.objective_notes.empty()) std::cout << "  objectives:\n";
        for (const auto& m : s.objectives) std::cout << "    " << m.label << ": " << m.text << "\n";
        for (const auto& n : s.objective_notes) std::cout << "    note: " << n << "\n";
      }
    });
  });
}

}  // namespace tava::cli
